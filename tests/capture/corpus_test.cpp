#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "capture/corpus.h"
#include "capture/corpus_check.h"
#include "platform/frames_csv.h"
#include "platform/wav.h"
#include "synthetic_take.h"

namespace th {
namespace {

using test::TempDir;

TEST(Corpus, CreateAndOpen)
{
	TempDir dir;
	CorpusInfo info;
	info.audioRate = 11025;
	info.audioChannels = 2;
	info.speaker = "Ada";
	auto c = Corpus::create(dir / "c", info);
	ASSERT_TRUE(c) << c.error().message();
	EXPECT_TRUE(fs::is_directory(dir / "c" / "takes"));
	auto o = Corpus::open(dir / "c");
	ASSERT_TRUE(o) << o.error().message();
	EXPECT_EQ(o->info().format, "talkinghead-corpus");
	EXPECT_EQ(o->info().version, 1);
	EXPECT_EQ(o->info().width, 360);
	EXPECT_EQ(o->info().height, 288);
	EXPECT_EQ(o->info().fps, 25);
	EXPECT_EQ(o->info().audioRate, 11025);
	EXPECT_EQ(o->info().audioChannels, 2);
	EXPECT_EQ(o->info().speaker, "Ada");
	EXPECT_TRUE(o->info().takes.empty());
	EXPECT_EQ(o->takeDir("x"), dir / "c" / "takes" / "x");
}

TEST(Corpus, CreateRefusesANonEmptyFolder)
{
	TempDir dir;
	ASSERT_TRUE(Corpus::create(dir / "c", {}));
	auto again = Corpus::create(dir / "c", {});
	ASSERT_FALSE(again);
	EXPECT_NE(again.error().message().find("already"), std::string::npos);
	fs::create_directories(dir / "other");
	test::writeText(dir / "other" / "notes.txt", "x");
	EXPECT_FALSE(Corpus::create(dir / "other", {}));
	// An existing empty folder is fine.
	fs::create_directories(dir / "empty");
	EXPECT_TRUE(Corpus::create(dir / "empty", {}));
	// Nonsense formats are refused.
	CorpusInfo bad;
	bad.fps = 0;
	EXPECT_FALSE(Corpus::create(dir / "bad", bad));
}

void expectOpenFails(const std::string &json, ErrorCode code, const std::string &needle)
{
	TempDir dir;
	fs::create_directories(dir / "c" / "takes");
	test::writeText(dir / "c" / "corpus.json", json);
	auto c = Corpus::open(dir / "c");
	ASSERT_FALSE(c) << json;
	EXPECT_EQ(c.error().code(), code) << c.error().message();
	EXPECT_NE(c.error().message().find("corpus.json"), std::string::npos);
	EXPECT_NE(c.error().message().find(needle), std::string::npos) << c.error().message();
}

TEST(Corpus, OpensALongTakeListAndFindsADuplicateAtItsEnd)
{
	// 200,000 takes: the duplicate test used to search the list for each.
	std::string takes;
	for (int i = 0; i < 200000; i++)
		takes += (i ? ",\"t" : "\"t") + std::to_string(i) + "\"";
	const std::string head = R"({"format":"talkinghead-corpus","version":1,"width":64,
		"height":48,"fps":25,"audio_rate":8000,"audio_channels":1,"speaker":"s","takes":[)";
	TempDir dir;
	fs::create_directories(dir / "c" / "takes");
	test::writeText(dir / "c" / "corpus.json", head + takes + "]}");
	Result<Corpus> c = Corpus::open(dir / "c");
	ASSERT_TRUE(c) << c.error().message();
	EXPECT_EQ(c->info().takes.size(), 200000u);
	test::writeText(dir / "c" / "corpus.json", head + takes + ",\"t123456\"]}");
	c = Corpus::open(dir / "c");
	ASSERT_FALSE(c);
	EXPECT_NE(c.error().message().find("lists \"t123456\" twice"), std::string::npos)
	        << c.error().message();
}

TEST(Corpus, OpenValidates)
{
	const std::string good = R"({"format":"talkinghead-corpus","version":1,"width":64,
		"height":48,"fps":25,"audio_rate":8000,"audio_channels":1,"speaker":"s","takes":[]})";
	{
		TempDir dir;
		fs::create_directories(dir / "c");
		test::writeText(dir / "c" / "corpus.json", good);
		ASSERT_TRUE(Corpus::open(dir / "c"));
	}
	auto with = [&](const std::string &from, const std::string &to) {
		std::string s = good;
		s.replace(s.find(from), from.size(), to);
		return s;
	};
	expectOpenFails("{\"format\": ", ErrorCode::Corrupt, "not valid JSON");
	expectOpenFails("[1,2]", ErrorCode::Corrupt, "not a JSON object");
	expectOpenFails(with("talkinghead-corpus", "other-corpus"), ErrorCode::Corrupt, "format");
	expectOpenFails(with("\"version\":1", "\"version\":2"), ErrorCode::Unsupported, "newer");
	expectOpenFails(with("\"version\":1", "\"version\":0"), ErrorCode::Corrupt, "version");
	expectOpenFails(with("\"width\":64", "\"width\":\"64\""), ErrorCode::Corrupt, "width");
	expectOpenFails(with("\"width\":64", "\"width\":-1"), ErrorCode::Corrupt, "width");
	expectOpenFails(with("\"fps\":25", "\"fps\":0"), ErrorCode::Corrupt, "fps");
	expectOpenFails(with("\"audio_rate\":8000,", ""), ErrorCode::Corrupt, "audio_rate");
	expectOpenFails(with("\"takes\":[]", "\"takes\":[\"a\",\"a\"]"), ErrorCode::Corrupt,
	                "twice");
	expectOpenFails(with("\"takes\":[]", "\"takes\":[\"../x\"]"), ErrorCode::Corrupt,
	                "take id");
	expectOpenFails(with("\"takes\":[]", "\"takes\":{}"), ErrorCode::Corrupt, "takes");
	// Nesting that would overflow the stack once the document is copied.
	expectOpenFails(with("\"speaker\":\"s\"",
	                     "\"speaker\":" + std::string(100000, '[') + std::string(100000, ']')),
	                ErrorCode::Corrupt, "nested deeper");
	TempDir dir;
	auto missing = Corpus::open(dir / "nothing");
	ASSERT_FALSE(missing);
	EXPECT_EQ(missing.error().code(), ErrorCode::NotFound);
}

TEST(Corpus, TakeIds)
{
	EXPECT_TRUE(isValidTakeId("s0001"));
	EXPECT_TRUE(isValidTakeId("take-2.b_c"));
	EXPECT_FALSE(isValidTakeId(""));
	EXPECT_FALSE(isValidTakeId(".hidden"));
	EXPECT_FALSE(isValidTakeId("a/b"));
	EXPECT_FALSE(isValidTakeId("a b"));
	EXPECT_FALSE(isValidTakeId(std::string(65, 'a')));
}

TEST(TakeWriter, WritesACompleteTake)
{
	TempDir dir;
	test::SyntheticSpec spec;
	Corpus corpus = test::makeSyntheticCorpus(dir, spec);
	EXPECT_EQ(corpus.info().takes, std::vector<std::string>{ "t1" });
	EXPECT_FALSE(fs::exists(corpus.partialTakeDir("t1")));

	// The registration is on disk, not only in this object.
	auto reopened = Corpus::open(corpus.dir());
	ASSERT_TRUE(reopened);
	EXPECT_EQ(reopened->info().takes, std::vector<std::string>{ "t1" });

	auto take = reopened->readTake("t1");
	ASSERT_TRUE(take) << take.error().message();
	EXPECT_EQ(take->id, "t1");
	EXPECT_EQ(take->transcript, "the synthetic sentence t1");
	EXPECT_EQ(take->frameCount, 10);
	EXPECT_DOUBLE_EQ(take->duration, 0.2);
	EXPECT_TRUE(take->complete);
	EXPECT_EQ(take->source, "test");
	EXPECT_EQ(take->audioStartNs, spec.firstFrameNs - spec.audioLeadNs);
	EXPECT_EQ(take->videoCodec, "MJPG");

	const fs::path td = corpus.takeDir("t1");
	auto ts = readFramesCsv(td / "frames.csv");
	ASSERT_TRUE(ts);
	ASSERT_EQ(ts->size(), 10u);
	EXPECT_EQ((*ts)[3], test::frameTimeNs(spec, 3));
	auto audio = readWav(td / "audio.wav");
	ASSERT_TRUE(audio);
	EXPECT_EQ(audio->samples, test::syntheticAudio(spec));
	auto phones = readHtkLabels(td / "phones.lab");
	ASSERT_TRUE(phones);
	EXPECT_EQ(phones->size(), 4u);
	auto marks = readLandmarksCsv(td / "landmarks.csv");
	ASSERT_TRUE(marks);
	EXPECT_EQ(marks->rows(), 10u);
	EXPECT_EQ(test::readText(td / "transcript.txt"), "the synthetic sentence t1\n");

	// The video holds the frames in order, decodable by OpenCV.
	cv::VideoCapture cap(td.string() + "/video.avi", cv::CAP_FFMPEG);
	ASSERT_TRUE(cap.isOpened());
	EXPECT_EQ(cap.get(cv::CAP_PROP_FPS), 50);
	cv::Mat img;
	int n = 0;
	while (cap.read(img)) {
		EXPECT_EQ(img.cols, 64);
		EXPECT_NEAR(test::squarePosition(img),
		            test::squarePosition(test::syntheticImage(n)), 1);
		n++;
	}
	EXPECT_EQ(n, 10);
}

TEST(TakeWriter, SameInputGivesTheSameFiles)
{
	TempDir a;
	TempDir b;
	Corpus ca = test::makeSyntheticCorpus(a);
	Corpus cb = test::makeSyntheticCorpus(b);
	for (const char *f : { "video.avi", "audio.wav", "frames.csv", "take.json", "phones.lab",
	                       "landmarks.csv" }) {
		const std::string x = test::readText(ca.takeDir("t1") / f);
		EXPECT_FALSE(x.empty()) << f;
		EXPECT_EQ(x, test::readText(cb.takeDir("t1") / f)) << f;
	}
}

TEST(TakeWriter, StoresACamerasJpegBytesUnchanged)
{
	TempDir dir;
	auto corpus = Corpus::create(dir / "c", test::syntheticCorpusInfo({}));
	ASSERT_TRUE(corpus);
	TakeInfo info;
	info.id = "cam";
	auto w = TakeWriter::begin(*corpus, info);
	ASSERT_TRUE(w);
	std::vector<std::vector<uint8_t>> sent;
	for (int i = 0; i < 3; i++) {
		std::vector<uint8_t> jpeg;
		ASSERT_TRUE(cv::imencode(".jpg", test::syntheticImage(i), jpeg,
		                         { cv::IMWRITE_JPEG_QUALITY, 70 + i }));
		ASSERT_TRUE((*w)->writeEncodedFrame(jpeg, 1000 + i * 20'000'000));
		sent.push_back(jpeg);
	}
	// Wrong size, and not a JPEG at all.
	std::vector<uint8_t> big;
	ASSERT_TRUE(cv::imencode(".jpg", cv::Mat(10, 10, CV_8UC3, cv::Scalar(0)), big));
	EXPECT_FALSE((*w)->writeEncodedFrame(big, 1'000'000'000));
	const std::vector<uint8_t> junk = { 1, 2, 3, 4, 5 };
	EXPECT_FALSE((*w)->writeEncodedFrame(junk, 1'000'000'000));
	// Time never goes backwards.
	EXPECT_FALSE((*w)->writeEncodedFrame(sent[0], 999));
	std::vector<int16_t> audio(480, 0);
	ASSERT_TRUE((*w)->writeAudio(audio));
	ASSERT_TRUE((*w)->commit());
	EXPECT_EQ((*w)->frameCount(), 3);

	// Packet for packet, the AVI holds the bytes as given (checked with
	// OpenCV's raw-stream mode, independent of our own reader).
	cv::VideoCapture cap;
	ASSERT_TRUE(cap.open(corpus->takeDir("cam").string() + "/video.avi", cv::CAP_FFMPEG,
	                     { cv::CAP_PROP_FORMAT, -1 }));
	cv::Mat packet;
	for (int i = 0; i < 3; i++) {
		ASSERT_TRUE(cap.read(packet)) << i;
		const std::vector<uint8_t> got(packet.data, packet.data + packet.total());
		EXPECT_EQ(got, sent[static_cast<size_t>(i)]) << i;
	}
}

TEST(TakeWriter, JpegQualityIsAnOption)
{
	TempDir dir;
	auto corpus = Corpus::create(dir / "c", test::syntheticCorpusInfo({}));
	ASSERT_TRUE(corpus);
	cv::Mat noisy(48, 64, CV_8UC3);
	cv::randu(noisy, cv::Scalar::all(0), cv::Scalar::all(255));
	uintmax_t sizes[2] = {};
	for (int k = 0; k < 2; k++) {
		TakeInfo info;
		info.id = "q" + std::to_string(k);
		auto w = TakeWriter::begin(*corpus, info);
		ASSERT_TRUE(w);
		EXPECT_EQ((*w)->jpegQuality(), 90);
		(*w)->setJpegQuality(k == 0 ? 20 : 98);
		for (int i = 0; i < 4; i++)
			ASSERT_TRUE((*w)->writeFrame(noisy, i * 20'000'000));
		ASSERT_TRUE((*w)->writeAudio(std::vector<int16_t>(640, 0)));
		ASSERT_TRUE((*w)->commit());
		sizes[k] = fs::file_size(corpus->takeDir(info.id) / "video.avi");
	}
	EXPECT_LT(sizes[0] * 2, sizes[1]);
}

TEST(TakeWriter, RefusesExistingIdsAndBadFrames)
{
	TempDir dir;
	Corpus corpus = test::makeSyntheticCorpus(dir);
	TakeInfo info;
	info.id = "t1";
	auto again = TakeWriter::begin(corpus, info);
	ASSERT_FALSE(again);
	EXPECT_NE(again.error().message().find("t1"), std::string::npos);
	info.id = "../escape";
	EXPECT_FALSE(TakeWriter::begin(corpus, info));

	info.id = "t2";
	auto w = TakeWriter::begin(corpus, info);
	ASSERT_TRUE(w);
	EXPECT_FALSE((*w)->writeFrame(cv::Mat(48, 64, CV_8UC1, cv::Scalar(0)), 0));
	EXPECT_FALSE((*w)->writeFrame(cv::Mat(47, 64, CV_8UC3, cv::Scalar(0)), 0));
	ASSERT_TRUE((*w)->writeFrame(test::syntheticImage(0), 100));
	EXPECT_FALSE((*w)->writeFrame(test::syntheticImage(1), 99));
	const int16_t odd[1] = { 0 };
	ASSERT_TRUE((*w)->writeAudio(odd)); // mono: any count is whole frames
}

TEST(TakeWriter, WithoutCommitTheDataStaysInThePartialFolder)
{
	TempDir dir;
	auto corpus = Corpus::create(dir / "c", test::syntheticCorpusInfo({}));
	ASSERT_TRUE(corpus);
	TakeInfo info;
	info.id = "cut";
	info.transcript = "interrupted";
	fs::path partial;
	{
		auto w = TakeWriter::begin(*corpus, info);
		ASSERT_TRUE(w);
		partial = (*w)->partialDir();
		EXPECT_EQ(partial, dir / "c" / "takes" / ".cut.partial");
		for (int i = 0; i < 4; i++)
			ASSERT_TRUE((*w)->writeFrame(test::syntheticImage(i), i * 20'000'000));
		ASSERT_TRUE((*w)->writeAudio(std::vector<int16_t>(500, 7)));
	} // destroyed without commit, as when recording is interrupted
	EXPECT_FALSE(fs::exists(corpus->takeDir("cut")));
	EXPECT_TRUE(corpus->info().takes.empty());
	auto reopened = Corpus::open(corpus->dir());
	ASSERT_TRUE(reopened);
	EXPECT_TRUE(reopened->info().takes.empty());
	// Everything captured is there and readable, marked incomplete.
	auto take = readTakeJson(partial / "take.json");
	ASSERT_TRUE(take) << take.error().message();
	EXPECT_FALSE(take->complete);
	EXPECT_EQ(take->frameCount, 4);
	auto ts = readFramesCsv(partial / "frames.csv");
	ASSERT_TRUE(ts);
	EXPECT_EQ(ts->size(), 4u);
	auto audio = probeWav(partial / "audio.wav");
	ASSERT_TRUE(audio) << audio.error().message();
	EXPECT_EQ(audio->frames, 500);
	cv::VideoCapture cap((partial / "video.avi").string(), cv::CAP_FFMPEG);
	int n = 0;
	cv::Mat img;
	while (cap.read(img))
		n++;
	EXPECT_EQ(n, 4);
	// A new take with that id is refused until the partial folder is dealt with.
	auto again = TakeWriter::begin(*corpus, info);
	ASSERT_FALSE(again);
	EXPECT_NE(again.error().message().find("interrupted"), std::string::npos);
}

TEST(TakeWriter, CommitValidatesLabelsAndLandmarks)
{
	TempDir dir;
	auto corpus = Corpus::create(dir / "c", test::syntheticCorpusInfo({}));
	ASSERT_TRUE(corpus);
	TakeInfo info;
	info.id = "v";
	auto w = TakeWriter::begin(*corpus, info);
	ASSERT_TRUE(w);
	for (int i = 0; i < 5; i++)
		ASSERT_TRUE((*w)->writeFrame(test::syntheticImage(i), i * 20'000'000));
	ASSERT_TRUE((*w)->writeAudio(std::vector<int16_t>(800, 0))); // 0.1 s at 8 kHz

	(*w)->setPhones({ { 0, 600'000, "sil" }, { 600'000, 1'100'000, "aa" } }); // to 0.11 s
	Status s = (*w)->commit();
	ASSERT_FALSE(s);
	EXPECT_NE(s.error().message().find("after the end of the audio"), std::string::npos)
	        << s.error().message();

	(*w)->setPhones({ { 0, 600'000, "sil" }, { 500'000, 1'000'000, "aa" } }); // overlap
	s = (*w)->commit();
	ASSERT_FALSE(s);
	EXPECT_NE(s.error().message().find("phones.lab"), std::string::npos) << s.error().message();

	(*w)->setPhones({ { 0, 600'000, "sil" }, { 600'000, 1'000'000, "aa" } });
	LandmarkTable t;
	t.numPoints = 1;
	t.frame = { 0, 1, 2, 3 };
	t.xy.assign(8, 1.0);
	(*w)->setLandmarks(t);
	s = (*w)->commit();
	ASSERT_FALSE(s);
	EXPECT_NE(s.error().message().find("landmarks"), std::string::npos) << s.error().message();

	t.frame.push_back(4);
	t.xy.assign(10, 1.0);
	(*w)->setLandmarks(t);
	// A gap between phones, which corpus check refuses, is refused here too.
	(*w)->setPhones({ { 0, 500'000, "sil" }, { 600'000, 1'000'000, "aa" } });
	s = (*w)->commit();
	ASSERT_FALSE(s);
	EXPECT_NE(s.error().message().find("phones.lab: gap before label 2"), std::string::npos)
	        << s.error().message();
	(*w)->setPhones({ { 0, 600'000, "sil" }, { 600'000, 1'000'000, "aa" } });
	// After a refused commit the writer takes the fix and commits.
	s = (*w)->commit();
	ASSERT_TRUE(s) << s.error().message();
	EXPECT_FALSE((*w)->commit());
	EXPECT_TRUE(fs::exists(corpus->takeDir("v") / "phones.lab"));
}

// The audio must last as long as the video to within a frame, as corpus
// check requires; a take whose audio is longer stays partial, nothing lost.
TEST(TakeWriter, CommitRefusesAudioThatDoesNotLastAsLongAsTheVideo)
{
	TempDir dir;
	auto corpus = Corpus::create(dir / "c", test::syntheticCorpusInfo({}));
	ASSERT_TRUE(corpus);
	for (int samples : { 1200, 400, 900 }) { // 0.15 s, 0.05 s, then 0.1125 s
		TakeInfo info;
		info.id = "a" + std::to_string(samples);
		auto w = TakeWriter::begin(*corpus, info);
		ASSERT_TRUE(w);
		for (int i = 0; i < 5; i++) // 0.1 s at 50 fps
			ASSERT_TRUE((*w)->writeFrame(test::syntheticImage(i), i * 20'000'000));
		ASSERT_TRUE(
		        (*w)->writeAudio(std::vector<int16_t>(static_cast<size_t>(samples), 0)));
		Status s = (*w)->commit();
		if (samples == 900) {
			EXPECT_TRUE(s) << s.error().message();
			continue;
		}
		ASSERT_FALSE(s);
		EXPECT_NE(s.error().message().find("audio.wav: lasts"), std::string::npos)
		        << s.error().message();
		EXPECT_TRUE(fs::exists(corpus->partialTakeDir(info.id) / "audio.wav"));
	}
	EXPECT_EQ(checkCorpus(corpus->dir()).size(), 2u) << "the two partial takes";
}

TEST(TakeWriter, LabelsMayEndWithinOneHtkUnitOfTheAudio)
{
	// At 22050 Hz the end of the audio falls between two 100 ns ticks; an
	// aligner rounding to the nearest tick must not be refused.
	EXPECT_EQ(htkEndOf(22050, 22050), 10'000'000);
	EXPECT_EQ(htkEndOf(36496, 22050), 16'551'474); // 16551473.92
	EXPECT_EQ(htkEndOf(5, 25), 2'000'000);
	EXPECT_EQ(htkEndOf(2997, 29.97), 1'000'000'000);
	TempDir dir;
	CorpusInfo ci = test::syntheticCorpusInfo({});
	ci.audioRate = 22050;
	ci.fps = 25;
	auto corpus = Corpus::create(dir / "c", ci);
	ASSERT_TRUE(corpus);
	for (int64_t extra : { 1, 0 }) {
		TakeInfo info;
		info.id = "r" + std::to_string(extra);
		auto w = TakeWriter::begin(*corpus, info);
		ASSERT_TRUE(w);
		for (int i = 0; i < 41; i++)
			ASSERT_TRUE((*w)->writeFrame(test::syntheticImage(i), i * 40'000'000));
		ASSERT_TRUE((*w)->writeAudio(std::vector<int16_t>(36496, 0)));
		(*w)->setPhones({ { 0, 16'551'474 + extra, "sil" } });
		Status s = (*w)->commit();
		EXPECT_EQ(s.ok(), extra == 0) << (s ? "" : s.error().message());
	}
	const std::vector<CheckFault> faults = checkCorpus(corpus->dir());
	// Only the take left partial by the refused commit.
	ASSERT_EQ(faults.size(), 1u) << faults[0].file << ": " << faults[0].fault;
	EXPECT_EQ(faults[0].file, corpus->partialTakeDir("r1"));
}

TEST(TakeWriter, SilentCorpusHasNoAudio)
{
	TempDir dir;
	test::SyntheticSpec spec;
	spec.audioRate = 0;
	Corpus corpus = test::makeSyntheticCorpus(dir, spec);
	EXPECT_FALSE(fs::exists(corpus.takeDir("t1") / "audio.wav"));
	TakeInfo info;
	info.id = "t2";
	auto w = TakeWriter::begin(corpus, info);
	ASSERT_TRUE(w);
	EXPECT_FALSE((*w)->writeAudio(std::vector<int16_t>(10, 0)));
}

TEST(TakeJson, RejectsBadFields)
{
	TempDir dir;
	TakeInfo info;
	info.id = "a";
	info.frameCount = 3;
	ASSERT_TRUE(writeTakeJson(dir / "take.json", info));
	ASSERT_TRUE(readTakeJson(dir / "take.json"));
	const std::string good = test::readText(dir / "take.json");
	auto expectBad = [&](const std::string &from, const std::string &to,
	                     const std::string &needle) {
		std::string s = good;
		ASSERT_NE(s.find(from), std::string::npos) << from;
		s.replace(s.find(from), from.size(), to);
		test::writeText(dir / "bad.json", s);
		auto r = readTakeJson(dir / "bad.json");
		ASSERT_FALSE(r) << s;
		EXPECT_NE(r.error().message().find("bad.json"), std::string::npos);
		EXPECT_NE(r.error().message().find(needle), std::string::npos)
		        << r.error().message();
	};
	expectBad("\"frame_count\": 3", "\"frame_count\": -3", "frame_count");
	expectBad("\"frame_count\": 3", "\"frame_count\": 3.5", "frame_count");
	expectBad("\"complete\": false", "\"complete\": \"no\"", "complete");
	expectBad("\"id\": \"a\"", "\"id\": \"a/b\"", "id");
	expectBad("\"talkinghead-take\"", "\"other\"", "format");
	expectBad("\"version\": 1", "\"version\": 7", "newer");
	expectBad("{", "[", "JSON");
}

} // namespace
} // namespace th
