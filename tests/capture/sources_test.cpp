#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "capture/file_frame_source.h"
#include "capture/paced_audio_source.h"
#include "capture/paced_frame_source.h"
#include "capture/source_factory.h"
#include "capture/take_frame_source.h"
#include "platform/clock.h"
#include "platform/wav.h"
#include "synthetic_take.h"

namespace th {
namespace {

using test::TempDir;

fs::path sharedData()
{
	if (const char *env = std::getenv("TH_DATA_DIR"))
		return env;
	return fs::path(TH_SOURCE_DIR) / ".." / "shared" / "data";
}

TEST(SourceUri, Parsing)
{
	auto p = parseSourceUri("file:/data/a.webm");
	ASSERT_TRUE(p);
	EXPECT_EQ(p->scheme, "file");
	EXPECT_EQ(p->path, "/data/a.webm");
	p = parseSourceUri("file:///data/a.webm");
	ASSERT_TRUE(p);
	EXPECT_EQ(p->path, "/data/a.webm");
	p = parseSourceUri("file://localhost/data/a.webm");
	ASSERT_TRUE(p);
	EXPECT_EQ(p->path, "/data/a.webm");
	EXPECT_FALSE(parseSourceUri("file://elsewhere/a.webm"));
	p = parseSourceUri("relative/dir/clip.avi");
	ASSERT_TRUE(p);
	EXPECT_EQ(p->scheme, "file");
	EXPECT_EQ(p->path, "relative/dir/clip.avi");
	p = parseSourceUri("TAKE:corpus/s0001");
	ASSERT_TRUE(p);
	EXPECT_EQ(p->scheme, "take");
	EXPECT_EQ(p->path, "corpus/s0001");
	p = parseSourceUri("v4l2:/dev/video0");
	ASSERT_TRUE(p);
	EXPECT_EQ(p->scheme, "v4l2");
	EXPECT_EQ(p->path, "/dev/video0");
	p = parseSourceUri("./odd:name.avi"); // no scheme can start with "."
	ASSERT_TRUE(p);
	EXPECT_EQ(p->scheme, "file");
	EXPECT_FALSE(parseSourceUri(""));
	EXPECT_FALSE(parseSourceUri("take:"));

	// An existing file whose name looks like a URI is still that file.
	TempDir dir;
	const fs::path odd = dir / "abc:def";
	test::writeText(odd, "x");
	p = parseSourceUri(odd.string());
	ASSERT_TRUE(p);
	EXPECT_EQ(p->scheme, "file");
}

TEST(SourceUri, QueryParameters)
{
	auto p = parseSourceUri("v4l2:/dev/video0?width=640&height=480&fps=29.97&format=MJPG");
	ASSERT_TRUE(p) << p.error().message();
	EXPECT_EQ(p->path, "/dev/video0");
	ASSERT_EQ(p->query.size(), 4u);
	EXPECT_TRUE(p->checkQueryKeys({ "width", "height", "fps", "format" }));
	EXPECT_EQ(*p->queryInt("width", 0, 1, 8192), 640);
	EXPECT_EQ(*p->queryInt("missing", 7, 1, 8192), 7);
	EXPECT_DOUBLE_EQ(*p->queryNumber("fps", 0, 1, 240), 29.97);
	EXPECT_EQ(p->queryString("format", "YUYV"), "MJPG");

	// Out of range, not a number, trailing junk: refused, naming the parameter.
	EXPECT_FALSE(p->queryInt("width", 0, 1, 320));
	EXPECT_FALSE(p->queryInt("fps", 0, 1, 240)); // 29.97 is not whole
	auto bad = parseSourceUri("alsa:default?rate=48k");
	ASSERT_TRUE(bad);
	auto r = bad->queryInt("rate", 48000, 8000, 192000);
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("rate=48k"), std::string::npos) << r.error().message();
	auto nan = parseSourceUri("alsa:default?period_ms=nan");
	ASSERT_TRUE(nan);
	EXPECT_FALSE(nan->queryNumber("period_ms", 10, 1, 1000));

	// A misspelt key is refused with the known ones listed.
	auto typo = parseSourceUri("alsa:default?rat=48000");
	ASSERT_TRUE(typo);
	Status st = typo->checkQueryKeys({ "rate", "channels" });
	ASSERT_FALSE(st);
	EXPECT_NE(st.error().message().find("\"rat\""), std::string::npos);
	EXPECT_NE(st.error().message().find("rate, channels"), std::string::npos);

	// Malformed and repeated items.
	EXPECT_FALSE(parseSourceUri("alsa:default?rate"));
	EXPECT_FALSE(parseSourceUri("alsa:default?=1"));
	EXPECT_FALSE(parseSourceUri("alsa:default?rate=1&rate=2"));
	EXPECT_FALSE(parseSourceUri("alsa:?rate=1")); // no device before the query
	// A file name may hold a "?": file: URIs have no query.
	auto f = parseSourceUri("file:/tmp/what?.avi");
	ASSERT_TRUE(f);
	EXPECT_EQ(f->path, "/tmp/what?.avi");
	EXPECT_TRUE(f->query.empty());
}

TEST(SourceFactory, UnsupportedSchemesSaySo)
{
	for (const char *uri : { "rtsp://host/x" }) {
		auto s = openFrameSource(uri);
		ASSERT_FALSE(s) << uri;
		EXPECT_EQ(s.error().code(), ErrorCode::Unsupported);
		EXPECT_NE(s.error().message().find(uri), std::string::npos) << s.error().message();
	}
	// alsa: is built in; a card that no machine has is refused by name.
	auto a = openAudioSource("alsa:hw:99");
	ASSERT_FALSE(a);
	EXPECT_NE(a.error().message().find("alsa:hw:99"), std::string::npos) << a.error().message();
	auto u = openFrameSource("gopher:x");
	ASSERT_FALSE(u);
	EXPECT_NE(u.error().message().find("unknown"), std::string::npos);
}

TEST(SourceFactory, BadTakeUris)
{
	TempDir dir;
	Corpus corpus = test::makeSyntheticCorpus(dir);
	EXPECT_EQ(openFrameSource("take:nocorpus").error().code(), ErrorCode::InvalidArgument);
	EXPECT_EQ(openFrameSource("take:" + corpus.dir().string() + "/.x").error().code(),
	          ErrorCode::InvalidArgument);
	auto missing = openFrameSource("take:" + corpus.dir().string() + "/t9");
	ASSERT_FALSE(missing);
	EXPECT_EQ(missing.error().code(), ErrorCode::NotFound);
	EXPECT_NE(missing.error().message().find("has no take \"t9\""), std::string::npos)
	        << missing.error().message();
	// A take's folder given as a path is not a folder of images: the message
	// says the URI that opens it.
	auto folder = openFrameSource((corpus.dir() / "takes" / "t1").string());
	ASSERT_FALSE(folder);
	EXPECT_NE(folder.error().message().find(
	                  "open it as take:" +
	                  fs::absolute(corpus.dir()).lexically_normal().string() + "/t1"),
	          std::string::npos)
	        << folder.error().message();
	EXPECT_TRUE(openFrameSource(
	        "take:" + fs::absolute(corpus.dir()).lexically_normal().string() + "/t1"));
	// A take has no parameters: a query is a mistake, not something to ignore.
	auto q = openFrameSource("take:" + corpus.dir().string() + "/t9?fps=5");
	ASSERT_FALSE(q);
	EXPECT_NE(q.error().message().find("unknown parameter \"fps\""), std::string::npos)
	        << q.error().message();
	EXPECT_FALSE(openAudioSource("take:" + corpus.dir().string() + "/t9?rate=5"));
	EXPECT_EQ(openFrameSource("take:" + (dir / "none").string() + "/t1").error().code(),
	          ErrorCode::NotFound);
	EXPECT_EQ(openFrameSource((dir / "none.avi").string()).error().code(), ErrorCode::NotFound);
	// A trailing slash is fine.
	EXPECT_TRUE(openFrameSource("take:" + corpus.dir().string() + "/t1/"));
}

TEST(TakeFrameSource, DeliversStoredBytesDecodedWithRecordedTimes)
{
	TempDir dir;
	test::SyntheticSpec spec;
	Corpus corpus = test::makeSyntheticCorpus(dir, spec);
	auto src = openFrameSource("take:" + corpus.dir().string() + "/t1");
	ASSERT_TRUE(src) << src.error().message();
	const FrameFormat &f = (*src)->format();
	EXPECT_EQ(f.width, 64);
	EXPECT_EQ(f.height, 48);
	EXPECT_EQ(f.fps, 50);
	EXPECT_EQ(f.pixelFormat, "MJPG");
	EXPECT_EQ((*src)->frameCount(), 10);
	EXPECT_EQ((*src)->uri(), "take:" + corpus.dir().string() + "/t1");

	Frame frame;
	for (int i = 0; i < 10; i++) {
		auto got = (*src)->read(frame);
		ASSERT_TRUE(got) << got.error().message();
		ASSERT_TRUE(*got);
		EXPECT_EQ(frame.index, i);
		EXPECT_EQ(frame.timestampNs, test::frameTimeNs(spec, i));
		ASSERT_FALSE(frame.encoded.empty());
		EXPECT_EQ(frame.encoded[0], 0xFF);
		EXPECT_EQ(frame.encoded[1], 0xD8);
		EXPECT_EQ(frame.image.type(), CV_8UC3);
		EXPECT_NEAR(test::squarePosition(frame.image),
		            test::squarePosition(test::syntheticImage(i)), 1);
		// The decoded image is what the stored bytes decode to (by another
		// decoder: libjpeg through OpenCV, so not bit for bit).
		cv::Mat again = cv::imdecode(frame.encoded, cv::IMREAD_COLOR);
		EXPECT_LT(cv::norm(again, frame.image, cv::NORM_L1) /
		                  static_cast<double>(again.total() * 3),
		          2.0);
	}
	const uint8_t *storage = frame.image.data;
	auto end = (*src)->read(frame);
	ASSERT_TRUE(end);
	EXPECT_FALSE(*end);
	EXPECT_EQ(frame.image.data, storage); // the buffer is reused, not reallocated
}

TEST(TakeFrameSource, CorruptTakesAreErrors)
{
	TempDir dir;
	Corpus corpus = test::makeSyntheticCorpus(dir);
	const fs::path csv = corpus.takeDir("t1") / "frames.csv";
	const std::string good = test::readText(csv);
	test::writeText(csv, good.substr(0, good.rfind('\n', good.size() - 2) + 1)); // 9 rows
	auto src = TakeFrameSource::open(corpus, "t1");
	ASSERT_FALSE(src);
	EXPECT_NE(src.error().message().find("frames.csv"), std::string::npos);
	test::writeText(csv, good);

	const fs::path video = corpus.takeDir("t1") / "video.avi";
	fs::resize_file(video, fs::file_size(video) / 2);
	auto half = TakeFrameSource::open(corpus, "t1");
	ASSERT_TRUE(half) << half.error().message();
	Frame frame;
	Result<bool> got = true;
	int n = 0;
	while (got && *got) {
		got = (*half)->read(frame);
		n += got && *got;
	}
	ASSERT_FALSE(got) << "a cut-off video must not look like a short take";
	EXPECT_NE(got.error().message().find("video.avi"), std::string::npos);
	EXPECT_LT(n, 10);
}

TEST(TakeFrameSource, ADamagedFrameIsAnError)
{
	TempDir dir;
	Corpus corpus = test::makeSyntheticCorpus(dir);
	// Damage the quantisation table of frame 3 inside video.avi.
	const fs::path video = corpus.takeDir("t1") / "video.avi";
	std::string bytes = test::readText(video);
	size_t at = 0;
	for (int soi = 0; soi < 4; soi++)
		at = bytes.find("\xFF\xD8\xFF", at + 1);
	ASSERT_NE(at, std::string::npos);
	const size_t dqt = bytes.find("\xFF\xDB", at);
	ASSERT_NE(dqt, std::string::npos);
	bytes[dqt + 2] = '\x7F';
	test::writeText(video, bytes);

	auto src = TakeFrameSource::open(corpus, "t1");
	ASSERT_TRUE(src);
	Frame frame;
	for (int i = 0; i < 3; i++)
		ASSERT_TRUE((*src)->read(frame));
	auto got = (*src)->read(frame);
	ASSERT_FALSE(got) << "frame 3 came back as an image";
	EXPECT_EQ(got.error().code(), ErrorCode::Corrupt);
	EXPECT_NE(got.error().message().find("video.avi: frame 3"), std::string::npos)
	        << got.error().message();
}

TEST(TakeAudioSource, BlocksAreOnTheFrameClock)
{
	TempDir dir;
	test::SyntheticSpec spec;
	Corpus corpus = test::makeSyntheticCorpus(dir, spec);
	auto audio = openAudioSource("take:" + corpus.dir().string() + "/t1");
	ASSERT_TRUE(audio) << audio.error().message();
	EXPECT_EQ((*audio)->format().sampleRate, 8000);
	EXPECT_EQ((*audio)->format().channels, 1);

	// The synthetic audio clicks at the capture time of frames 0 and 5; find the
	// clicks in the blocks and compare their times with frames.csv.
	AudioBlock block;
	std::vector<int64_t> clicks;
	int64_t expectedFirst = 0;
	while (true) {
		auto got = (*audio)->read(block, 333);
		ASSERT_TRUE(got);
		if (!*got)
			break;
		EXPECT_EQ(block.firstFrame, expectedFirst);
		EXPECT_EQ(block.timestampNs,
		          spec.firstFrameNs - spec.audioLeadNs + block.firstFrame * 125'000);
		EXPECT_LE(block.frames(1), 333u);
		for (size_t i = 0; i < block.samples.size(); i++)
			if (block.samples[i] > 20000)
				clicks.push_back(block.timestampNs +
				                 static_cast<int64_t>(i) * 125'000);
		expectedFirst += static_cast<int64_t>(block.frames(1));
	}
	EXPECT_EQ(expectedFirst, 1600);
	ASSERT_EQ(clicks.size(), 2u);
	auto frames = openFrameSource("take:" + corpus.dir().string() + "/t1");
	ASSERT_TRUE(frames);
	Frame frame;
	std::vector<int64_t> frameTimes;
	while (*(*frames)->read(frame))
		frameTimes.push_back(frame.timestampNs);
	// Within one sample period (125 us at 8 kHz).
	EXPECT_NEAR(static_cast<double>(clicks[0]), static_cast<double>(frameTimes[0]), 125'000);
	EXPECT_NEAR(static_cast<double>(clicks[1]), static_cast<double>(frameTimes[5]), 125'000);
}

TEST(FileFrameSource, ImageFolderInNameOrder)
{
	TempDir dir;
	fs::create_directories(dir / "imgs");
	for (int i : { 2, 0, 1 })
		ASSERT_TRUE(
		        cv::imwrite((dir / "imgs" / ("f" + std::to_string(i) + ".png")).string(),
		                    test::syntheticImage(i)));
	test::writeText(dir / "imgs" / "notes.txt", "not an image");
	auto src = openFrameSource("file:" + (dir / "imgs").string());
	ASSERT_TRUE(src) << src.error().message();
	EXPECT_EQ((*src)->format().fps, 25);
	EXPECT_EQ((*src)->format().width, 64);
	EXPECT_EQ((*src)->frameCount(), 3);
	Frame frame;
	for (int i = 0; i < 3; i++) {
		auto got = (*src)->read(frame);
		ASSERT_TRUE(got && *got);
		EXPECT_EQ(frame.index, i);
		EXPECT_EQ(frame.timestampNs, i * 40'000'000);
		EXPECT_TRUE(frame.encoded.empty());
		// PNG is lossless: exactly the image written.
		EXPECT_EQ(cv::norm(frame.image, test::syntheticImage(i), cv::NORM_INF), 0);
	}
	EXPECT_FALSE(*(*src)->read(frame));

	// A folder whose images differ in size is refused at the odd one.
	ASSERT_TRUE(cv::imwrite((dir / "imgs" / "f3.png").string(), cv::Mat(5, 5, CV_8UC3)));
	auto mixed = openFrameSource((dir / "imgs").string());
	ASSERT_TRUE(mixed);
	Result<bool> got = true;
	while (got && *got)
		got = (*mixed)->read(frame);
	ASSERT_FALSE(got);
	EXPECT_NE(got.error().message().find("f3.png"), std::string::npos);

	fs::create_directories(dir / "empty");
	EXPECT_EQ(openFrameSource((dir / "empty").string()).error().code(), ErrorCode::NotFound);
	test::writeText(dir / "junk.avi", "not a video");
	EXPECT_EQ(openFrameSource((dir / "junk.avi").string()).error().code(), ErrorCode::Corrupt);
}

TEST(FileFrameSource, VideoFileTimesFromItsFrameRate)
{
	TempDir dir;
	Corpus corpus = test::makeSyntheticCorpus(dir);
	// Any video file: here a take's AVI opened as a plain file.
	auto src = openFrameSource((corpus.takeDir("t1") / "video.avi").string());
	ASSERT_TRUE(src) << src.error().message();
	EXPECT_EQ((*src)->format().fps, 50);
	EXPECT_EQ((*src)->format().pixelFormat, "BGR3");
	EXPECT_EQ((*src)->frameCount(), 10);
	Frame frame;
	int n = 0;
	while (*(*src)->read(frame)) {
		EXPECT_EQ(frame.index, n);
		EXPECT_EQ(frame.timestampNs, n * 20'000'000);
		EXPECT_NEAR(test::squarePosition(frame.image),
		            test::squarePosition(test::syntheticImage(n)), 1);
		n++;
	}
	EXPECT_EQ(n, 10);
}

TEST(FileFrameSource, AFrameThatDoesNotDecodeLeavesAGapNotARenumbering)
{
	TempDir dir;
	test::SyntheticSpec spec;
	spec.frames = 12;
	Corpus corpus = test::makeSyntheticCorpus(dir, spec);
	const fs::path video = corpus.takeDir("t1") / "video.avi";
	// Frames 4 and 5 lose their JPEG data (the chunks keep their sizes).
	std::string avi = test::readText(video);
	size_t at = avi.find("movi"); // the frames' chunks follow it, in order
	ASSERT_NE(at, std::string::npos);
	for (int k = 0; k <= 5; ++k) {
		at = avi.find("00dc", at + 4);
		ASSERT_NE(at, std::string::npos);
		if (k >= 4) {
			uint32_t size = 0;
			std::memcpy(&size, avi.data() + at + 4, 4);
			std::fill_n(avi.begin() + static_cast<std::ptrdiff_t>(at + 8), size, '\0');
		}
	}
	test::writeText(video, avi);
	auto src = FileFrameSource::open(video);
	ASSERT_TRUE(src) << src.error().message();
	Frame frame;
	std::vector<int64_t> indices;
	for (;;) {
		Result<bool> got = (*src)->read(frame);
		ASSERT_TRUE(got) << got.error().message();
		if (!*got)
			break;
		indices.push_back(frame.index);
		// Each frame is the one its index says, at its own time.
		EXPECT_EQ(frame.timestampNs, frame.index * 20'000'000);
		EXPECT_NEAR(
		        test::squarePosition(frame.image),
		        test::squarePosition(test::syntheticImage(static_cast<int>(frame.index))),
		        1);
	}
	EXPECT_EQ(indices, (std::vector<int64_t>{ 0, 1, 2, 3, 6, 7, 8, 9, 10, 11 }));
	EXPECT_EQ((*src)->framesSkipped(), 2);
}

TEST(FileFrameSource, FgnetWebm)
{
	const fs::path webm = sharedData() / "franck" / "franck.webm";
	if (!fs::exists(webm))
		GTEST_SKIP() << webm << " not found; set TH_DATA_DIR to the shared data folder";
	auto src = openFrameSource("file:" + webm.string());
	ASSERT_TRUE(src) << src.error().message();
	EXPECT_EQ((*src)->format().width, 360);
	EXPECT_EQ((*src)->format().height, 288);
	EXPECT_EQ((*src)->format().fps, 25);
	Frame frame;
	for (int i = 0; i < 3; i++) {
		auto got = (*src)->read(frame);
		ASSERT_TRUE(got && *got);
		EXPECT_EQ(frame.timestampNs, i * 40'000'000);
		EXPECT_EQ(frame.image.size(), cv::Size(360, 288));
	}
}

TEST(FileAudioSource, WavFromZero)
{
	TempDir dir;
	AudioClip clip;
	clip.sampleRate = 16000;
	clip.channels = 2;
	for (int i = 0; i < 2000; i++)
		clip.samples.push_back(static_cast<int16_t>(i));
	ASSERT_TRUE(writeWav(dir / "a.wav", clip));
	auto src = openAudioSource((dir / "a.wav").string());
	ASSERT_TRUE(src) << src.error().message();
	EXPECT_EQ((*src)->format().channels, 2);
	AudioBlock block;
	ASSERT_TRUE(*(*src)->read(block, 300));
	EXPECT_EQ(block.frames(2), 300u);
	EXPECT_EQ(block.timestampNs, 0);
	ASSERT_TRUE(*(*src)->read(block, 1000));
	EXPECT_EQ(block.firstFrame, 300);
	EXPECT_EQ(block.frames(2), 700u); // what is left
	EXPECT_EQ(block.timestampNs, 300 * kNsPerSecond / 16000);
	EXPECT_EQ(block.samples[0], 600);
	EXPECT_FALSE(*(*src)->read(block, 1000));
	EXPECT_FALSE((*src)->read(block, 0));
}

// Replays a list of timestamps, sleeping `slowNs` inside the read of frame `slowIndex`.
class ScriptedSource : public FrameSource
{
public:
	ScriptedSource(std::vector<int64_t> ts, int64_t slowIndex, int64_t slowNs)
	        : ts_(std::move(ts)), slowIndex_(slowIndex), slowNs_(slowNs)
	{
		format_.width = 4;
		format_.height = 4;
		format_.fps = 50;
		format_.pixelFormat = "BGR3";
	}
	const FrameFormat &format() const override { return format_; }
	Result<bool> read(Frame &frame) override
	{
		if (next_ >= static_cast<int64_t>(ts_.size()))
			return false;
		if (next_ == slowIndex_)
			sleepUntilNs(monotonicNs() + slowNs_);
		frame.index = next_;
		frame.timestampNs = ts_[static_cast<size_t>(next_++)];
		return true;
	}
	const std::string &uri() const override { return uri_; }

private:
	std::vector<int64_t> ts_;
	int64_t slowIndex_;
	int64_t slowNs_;
	int64_t next_ = 0;
	FrameFormat format_;
	std::string uri_ = "scripted:";
};

constexpr int64_t kMs = 1'000'000;
// How late a paced item may be: wake-up latency of a sleeping thread. The
// typical (median) item must be within kLateToleranceNs, every item within
// kWorstLateNs (one lost time slice on a busy machine).
constexpr int64_t kLateToleranceNs = 5 * kMs;
constexpr int64_t kWorstLateNs = 20 * kMs;
// Timing attempts: "never early" must hold in every attempt (it follows from
// absolute deadlines, whatever the load); "on time" depends on the scheduler,
// and on a machine running other builds and tests one attempt can lose time
// slices. A pacing bug (relative sleeps that drift, no sleep at all) fails
// every attempt.
constexpr int kTimingAttempts = 5;

template <typename Attempt>
void expectOnTimeWithin(int attempts, Attempt attempt)
{
	std::string fault;
	for (int i = 0; i < attempts; i++) {
		fault = attempt();
		if (fault.empty() || ::testing::Test::HasFatalFailure())
			return;
	}
	ADD_FAILURE() << "late in all " << attempts << " attempts; last: " << fault;
}

// Lateness of each delivery against its due time (the start plus its timestamp
// offset); negative means early.
std::vector<int64_t> paceFrames(FrameSource &src, int64_t startNs, int64_t firstTs)
{
	std::vector<int64_t> late;
	Frame frame;
	while (true) {
		auto got = src.read(frame);
		EXPECT_TRUE(got);
		if (!got || !*got)
			break;
		const int64_t now = monotonicNs();
		late.push_back(now - (startNs + frame.timestampNs - firstTs));
	}
	return late;
}

int64_t median(std::vector<int64_t> v)
{
	std::sort(v.begin(), v.end());
	return v[v.size() / 2];
}

std::string describeLateness(const std::vector<int64_t> &late);

// Empty when the lateness is within bounds, else a description.
std::string latenessFault(const std::vector<int64_t> &late)
{
	if (late.empty())
		return "nothing delivered";
	if (median(late) > kLateToleranceNs ||
	    *std::max_element(late.begin(), late.end()) > kWorstLateNs)
		return describeLateness(late);
	return {};
}

std::string describeLateness(const std::vector<int64_t> &late)
{
	std::string s = "lateness (us):";
	for (int64_t l : late)
		s += " " + std::to_string(l / 1000);
	return s;
}

TEST(PacedReplay, FramesArriveAtTheirTimestamps)
{
	TempDir dir;
	test::SyntheticSpec spec; // 10 frames at 50 fps
	Corpus corpus = test::makeSyntheticCorpus(dir, spec);
	SourceOptions options;
	options.paced = true;
	expectOnTimeWithin(kTimingAttempts, [&]() -> std::string {
		auto src = openFrameSource("take:" + corpus.dir().string() + "/t1", options);
		EXPECT_TRUE(src);
		if (!src)
			return {};
		const int64_t start = monotonicNs();
		const std::vector<int64_t> late = paceFrames(**src, start, spec.firstFrameNs);
		const int64_t total = monotonicNs() - start;
		EXPECT_EQ(late.size(), 10u);
		for (size_t i = 0; i < late.size(); i++)
			EXPECT_GE(late[i], 0) << "frame " << i << " delivered early";
		EXPECT_GE(total, 180 * kMs); // 9 frame periods of 20 ms
		return latenessFault(late);
	});
}

TEST(PacedReplay, ASlowReadDelaysOnlyItsOwnFrame)
{
	// 8 frames 20 ms apart; reading frame 3 takes 50 ms. With absolute deadlines
	// frames 3 and 4 are late, and frame 5 is back on its own time.
	std::vector<int64_t> ts;
	for (int i = 0; i < 8; i++)
		ts.push_back(1'000 * kMs + i * 20 * kMs);
	expectOnTimeWithin(kTimingAttempts, [&]() -> std::string {
		PacedFrameSource src(std::make_unique<ScriptedSource>(ts, 3, 50 * kMs), nullptr);
		const int64_t start = monotonicNs();
		const std::vector<int64_t> late = paceFrames(src, start, ts[0]);
		EXPECT_EQ(late.size(), 8u);
		if (late.size() != 8u)
			return {};
		for (int64_t l : late)
			EXPECT_GE(l, 0);
		EXPECT_GE(late[3], 25 * kMs);
		// No drift: the frames after the slow one are on time again.
		std::vector<int64_t> others;
		for (size_t i : { 0u, 1u, 2u, 5u, 6u, 7u })
			others.push_back(late[i]);
		if (!latenessFault(others).empty())
			return describeLateness(late);
		return {};
	});
}

TEST(PacedReplay, AudioAndVideoShareOneClock)
{
	TempDir dir;
	test::SyntheticSpec spec;
	Corpus corpus = test::makeSyntheticCorpus(dir, spec);
	const std::string uri = "take:" + corpus.dir().string() + "/t1";
	expectOnTimeWithin(kTimingAttempts, [&]() -> std::string {
		SourceOptions options;
		options.paced = true;
		options.paceClock = std::make_shared<PaceClock>();
		auto video = openFrameSource(uri, options);
		auto audio = openAudioSource(uri, options);
		EXPECT_TRUE(video);
		EXPECT_TRUE(audio);
		if (!video || !audio)
			return {};

		// Audio and video read on their own threads, as the live pipeline
		// does. Each delivery is recorded with the timestamp at which it was due.
		struct Delivery {
			int64_t dueTs; // a frame's timestamp; an audio block's end
			int64_t at;    // monotonic time of delivery
		};
		std::vector<Delivery> frames;
		std::vector<Delivery> blocks;
		std::thread audioThread([&] {
			AudioBlock block;
			while (true) {
				auto got = (*audio)->read(block, 200); // 25 ms blocks
				if (!got || !*got)
					break;
				blocks.push_back({ block.timestampNs + 25 * kMs, monotonicNs() });
			}
		});
		Frame frame;
		while (true) {
			auto got = (*video)->read(frame);
			if (!got || !*got)
				break;
			frames.push_back({ frame.timestampNs, monotonicNs() });
		}
		audioThread.join();
		EXPECT_EQ(frames.size(), 10u);
		EXPECT_EQ(blocks.size(), 8u);
		if (frames.size() != 10u || blocks.size() != 8u)
			return {};

		// Whichever stream came first anchored the clock; the mapping is fixed
		// now, and every item of both streams was delivered on it.
		std::vector<int64_t> late;
		for (const auto *list : { &frames, &blocks })
			for (const Delivery &d : *list) {
				const int64_t l = d.at - options.paceClock->deadlineNs(d.dueTs);
				EXPECT_GE(l, 0) << "delivered early";
				late.push_back(l);
			}
		if (std::string fault = latenessFault(late); !fault.empty())
			return fault;
		// So a frame and the audio captured with it come out together: the
		// block holding frame 5's click (at 112 ms of audio, block 100-125 ms)
		// is delivered 13 ms after frame 5.
		const int64_t skew = blocks[4].at - frames[5].at;
		if (std::abs(skew - 13 * kMs) > 2 * kLateToleranceNs)
			return "frame 5 and its audio block " + std::to_string(skew / 1000) +
			       " us apart, expected 13000";
		return {};
	});
}

} // namespace
} // namespace th
