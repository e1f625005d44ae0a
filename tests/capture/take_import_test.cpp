// Recordings made with the project's MP4 writer (H.264 or FFmpeg's fallback,
// AAC) imported as takes: frames, their container times, the audio laid on the
// frames' clock, and every refusal leaving nothing behind.

#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

extern "C" {
#include <libavformat/avformat.h>
#include <libavutil/channel_layout.h>
}

#include "capture/corpus_check.h"
#include "capture/take_frame_source.h"
#include "capture/take_import.h"
#include "capture/video_packet_reader.h"
#include "platform/frames_csv.h"
#include "platform/wav.h"
#include "render/video_writer.h"
#include "temp_dir.h"

namespace th {
namespace {

using test::TempDir;

struct ClipSpec {
	int width = 160;
	int height = 120;
	double fps = 25;
	int frames = 30;
	int audioRate = 16000;     // 0: no audio stream
	double burstSeconds = 0.5; // a 1 kHz tone of 100 ms starts here
};

// Frame k: a grey gradient with a bright square whose place says k.
cv::Mat clipFrame(const ClipSpec &spec, int k)
{
	cv::Mat image(spec.height, spec.width, CV_8UC3);
	for (int y = 0; y < spec.height; y++)
		for (int x = 0; x < spec.width; x++)
			image.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uint8_t>(40 + x / 2),
			                                      static_cast<uint8_t>(60 + y / 2), 90);
	const int side = 16;
	const int x = (k * 5) % (spec.width - side);
	cv::rectangle(image, cv::Rect(x, spec.height / 2 - side / 2, side, side),
	              cv::Scalar(240, 240, 240), cv::FILLED);
	return image;
}

// The clip, or a skip when this FFmpeg cannot write MP4.
void writeClip(const fs::path &path, const ClipSpec &spec)
{
	VideoFileFormat format;
	format.width = spec.width;
	format.height = spec.height;
	format.fps = spec.fps;
	format.audioRate = spec.audioRate;
	format.audioChannels = spec.audioRate > 0 ? 1 : 0;
	auto writer = Mp4Writer::open(path, format);
	if (!writer && writer.error().code() == ErrorCode::Unsupported)
		GTEST_SKIP() << writer.error().message();
	ASSERT_TRUE(writer) << writer.error().message();
	for (int k = 0; k < spec.frames; k++)
		ASSERT_TRUE((*writer)->writeFrame(clipFrame(spec, k)));
	if (spec.audioRate > 0) {
		const auto total = static_cast<size_t>(spec.frames / spec.fps * spec.audioRate);
		std::vector<int16_t> audio(total, 0);
		const auto from = static_cast<size_t>(spec.burstSeconds * spec.audioRate);
		for (size_t i = from; i < std::min(total, from + spec.audioRate / 10); i++)
			audio[i] = static_cast<int16_t>(
			        12000 * std::sin(2 * M_PI * 1000.0 * static_cast<double>(i - from) /
			                         spec.audioRate));
		ASSERT_TRUE((*writer)->writeAudio(audio));
	}
	ASSERT_TRUE((*writer)->close());
}

// A camera's clip: MJPEG frames at the given times (ms, an uneven rate) and
// 16-bit PCM starting `audioStartMs` after the first frame, with the burst at
// `spec.burstSeconds` of the frames' clock; in Matroska, whose times are exact
// milliseconds. `jpegs` gets the frames' bytes.
void writeMjpegClip(const fs::path &path, const ClipSpec &spec, const std::vector<int64_t> &frameMs,
                    int64_t audioStartMs, std::vector<std::vector<uint8_t>> &jpegs)
{
	AVFormatContext *ctx = nullptr;
	ASSERT_GE(avformat_alloc_output_context2(&ctx, nullptr, "matroska", path.c_str()), 0);
	std::unique_ptr<AVFormatContext, void (*)(AVFormatContext *)> owner(
	        ctx, [](AVFormatContext *c) {
		        avio_closep(&c->pb);
		        avformat_free_context(c);
	        });
	AVStream *video = avformat_new_stream(ctx, nullptr);
	AVStream *audio = avformat_new_stream(ctx, nullptr);
	ASSERT_TRUE(video && audio);
	video->codecpar->codec_type = AVMEDIA_TYPE_VIDEO;
	video->codecpar->codec_id = AV_CODEC_ID_MJPEG;
	video->codecpar->width = spec.width;
	video->codecpar->height = spec.height;
	video->time_base = { 1, 1000 };
	audio->codecpar->codec_type = AVMEDIA_TYPE_AUDIO;
	audio->codecpar->codec_id = AV_CODEC_ID_PCM_S16LE;
	audio->codecpar->sample_rate = spec.audioRate;
	av_channel_layout_default(&audio->codecpar->ch_layout, 1);
	audio->codecpar->bits_per_coded_sample = 16;
	audio->codecpar->block_align = 2;
	audio->time_base = { 1, spec.audioRate };
	ASSERT_GE(avio_open(&ctx->pb, path.c_str(), AVIO_FLAG_WRITE), 0);
	ASSERT_GE(avformat_write_header(ctx, nullptr), 0);

	std::unique_ptr<AVPacket, void (*)(AVPacket *)> packet(
	        av_packet_alloc(), [](AVPacket *p) { av_packet_free(&p); });
	auto write = [&](AVStream *stream, const uint8_t *data, size_t size, int64_t pts,
	                 AVRational base) {
		ASSERT_GE(av_new_packet(packet.get(), static_cast<int>(size)), 0);
		std::copy(data, data + size, packet->data);
		packet->stream_index = stream->index;
		packet->pts = packet->dts = av_rescale_q(pts, base, stream->time_base);
		ASSERT_GE(av_interleaved_write_frame(ctx, packet.get()), 0);
	};
	for (size_t k = 0; k < frameMs.size(); k++) {
		std::vector<uint8_t> jpeg;
		ASSERT_TRUE(cv::imencode(".jpg", clipFrame(spec, static_cast<int>(k)), jpeg));
		write(video, jpeg.data(), jpeg.size(), frameMs[k], { 1, 1000 });
		jpegs.push_back(std::move(jpeg));
	}
	const int64_t lastMs = frameMs.back() + 40;
	const auto total = static_cast<size_t>((lastMs - audioStartMs) * spec.audioRate / 1000);
	std::vector<int16_t> samples(total, 0);
	const auto from = static_cast<size_t>(
	        (spec.burstSeconds - static_cast<double>(audioStartMs) * 1e-3) * spec.audioRate);
	for (size_t i = from; i < std::min(total, from + spec.audioRate / 10); i++)
		samples[i] = static_cast<int16_t>(
		        12000 * std::sin(2 * M_PI * 1000.0 * static_cast<double>(i - from) /
		                         spec.audioRate));
	for (size_t i = 0; i < total; i += 1024) {
		const size_t n = std::min<size_t>(1024, total - i);
		write(audio, reinterpret_cast<const uint8_t *>(samples.data() + i), n * 2,
		      audioStartMs * spec.audioRate / 1000 + static_cast<int64_t>(i),
		      { 1, spec.audioRate });
	}
	ASSERT_GE(av_write_trailer(ctx), 0);
}

// Where the burst starts: the first sample louder than a quarter of its peak.
double burstStart(const AudioClip &clip)
{
	for (size_t i = 0; i < clip.samples.size(); i++)
		if (std::abs(clip.samples[i]) > 3000)
			return static_cast<double>(i) / clip.sampleRate;
	return -1;
}

TEST(TakeImport, AnMp4BecomesATakeOfANewCorpus)
{
	TempDir dir;
	const ClipSpec spec;
	writeClip(dir / "clip.mp4", spec);
	if (HasFatalFailure() || IsSkipped())
		return;

	TakeImportOptions options;
	options.recording = dir / "clip.mp4";
	options.transcript = "  the quick\nbrown  fox \n";
	auto report = importTake(dir / "c", options);
	ASSERT_TRUE(report) << report.error().message();
	EXPECT_EQ(report->id, "s0001");
	EXPECT_TRUE(report->createdCorpus);
	EXPECT_FALSE(report->copiedMjpeg);
	EXPECT_NE(report->sourceCodec, "mjpeg");
	EXPECT_EQ(report->frames, spec.frames);
	EXPECT_EQ(report->sourceAudioRate, spec.audioRate);
	// The writer starts both streams at 0 (FFmpeg's edit list hides AAC's priming).
	EXPECT_LE(std::abs(report->audioOffsetNs), 2'000'000);

	auto corpus = Corpus::open(dir / "c");
	ASSERT_TRUE(corpus) << corpus.error().message();
	EXPECT_EQ(corpus->info().width, spec.width);
	EXPECT_EQ(corpus->info().height, spec.height);
	EXPECT_DOUBLE_EQ(corpus->info().fps, spec.fps);
	EXPECT_EQ(corpus->info().audioRate, spec.audioRate);
	EXPECT_EQ(corpus->info().audioChannels, 1);
	EXPECT_EQ(corpus->info().takes, std::vector<std::string>{ "s0001" });

	auto take = corpus->readTake("s0001");
	ASSERT_TRUE(take) << take.error().message();
	EXPECT_EQ(take->transcript, "the quick brown fox");
	EXPECT_EQ(take->frameCount, spec.frames);
	EXPECT_EQ(take->videoCodec, "MJPG");
	EXPECT_EQ(take->source, "file:" + (dir / "clip.mp4").string());
	EXPECT_EQ(take->audioStartNs, 0);

	auto times = readFramesCsv(corpus->takeDir("s0001") / "frames.csv");
	ASSERT_TRUE(times) << times.error().message();
	ASSERT_EQ(times->size(), static_cast<size_t>(spec.frames));
	for (size_t k = 0; k < times->size(); k++)
		EXPECT_EQ((*times)[k], static_cast<int64_t>(k) * 40'000'000) << "frame " << k;

	auto audio = readWav(corpus->takeDir("s0001") / "audio.wav");
	ASSERT_TRUE(audio) << audio.error().message();
	EXPECT_EQ(audio->sampleRate, spec.audioRate);
	EXPECT_EQ(audio->channels, 1);
	EXPECT_EQ(audio->frames(), static_cast<size_t>(spec.frames / spec.fps * spec.audioRate));
	EXPECT_NEAR(burstStart(*audio), spec.burstSeconds, 0.005);

	// The take reader sees the recording's pictures.
	auto frames = TakeFrameSource::open(*corpus, "s0001");
	ASSERT_TRUE(frames) << frames.error().message();
	Frame frame;
	for (int k = 0; k < spec.frames; k++) {
		auto got = (*frames)->read(frame);
		ASSERT_TRUE(got && *got) << "frame " << k;
		if (k == 17) {
			cv::Mat diff;
			cv::absdiff(frame.image, clipFrame(spec, k), diff);
			EXPECT_LT(cv::mean(diff)[0], 4.0) << "frame 17 is not the recording's";
		}
	}

	const std::vector<CheckFault> faults = checkCorpus(dir / "c");
	for (const CheckFault &f : faults)
		ADD_FAILURE() << f.file.string() << ": " << f.fault;
	EXPECT_FALSE(fs::exists(corpus->partialTakeDir("s0001")));
}

TEST(TakeImport, MjpegIsStoredUntouchedAtTheContainersFrameTimes)
{
	TempDir dir;
	ClipSpec spec;
	spec.burstSeconds = 0.6;
	// A camera that slows down and drops a frame: the times are the take's.
	std::vector<int64_t> frameMs;
	for (int64_t k = 0, t = 0; k < 20; k++, t += k < 10 ? 40 : 50)
		frameMs.push_back(k == 15 ? t + 10 : t);
	std::vector<std::vector<uint8_t>> jpegs;
	writeMjpegClip(dir / "camera.mkv", spec, frameMs, 100, jpegs);
	if (HasFatalFailure())
		return;

	TakeImportOptions options;
	options.recording = dir / "camera.mkv";
	options.transcript = "hello";
	auto report = importTake(dir / "c", options);
	ASSERT_TRUE(report) << report.error().message();
	EXPECT_TRUE(report->copiedMjpeg);
	EXPECT_EQ(report->sourceCodec, "mjpeg");
	EXPECT_EQ(report->frames, 20);
	EXPECT_EQ(report->audioOffsetNs, 100'000'000);

	auto corpus = Corpus::open(dir / "c");
	ASSERT_TRUE(corpus) << corpus.error().message();
	// Matroska gives no average rate: 19 frame intervals over 860 ms.
	EXPECT_NEAR(corpus->info().fps, 19 / 0.86, 1e-6);
	const fs::path take = corpus->takeDir("s0001");
	auto times = readFramesCsv(take / "frames.csv");
	ASSERT_TRUE(times) << times.error().message();
	ASSERT_EQ(times->size(), frameMs.size());
	for (size_t k = 0; k < frameMs.size(); k++)
		EXPECT_EQ((*times)[k], frameMs[k] * 1'000'000) << "frame " << k;

	auto packets = VideoPacketReader::open(take / "video.avi");
	ASSERT_TRUE(packets) << packets.error().message();
	std::vector<uint8_t> data;
	for (size_t k = 0; k < jpegs.size(); k++) {
		auto got = (*packets)->next(data);
		ASSERT_TRUE(got && *got) << "frame " << k;
		EXPECT_EQ(data, jpegs[k]) << "frame " << k << " was not stored as it came";
	}

	// The sound starts 100 ms after the first frame: silence until then.
	auto audio = readWav(take / "audio.wav");
	ASSERT_TRUE(audio) << audio.error().message();
	const double fps = corpus->info().fps;
	EXPECT_EQ(audio->frames(), static_cast<size_t>(std::llround(20 / fps * spec.audioRate)));
	EXPECT_NEAR(burstStart(*audio), spec.burstSeconds, 0.002);
	EXPECT_TRUE(checkCorpus(dir / "c").empty());
}

TEST(TakeImport, IdsFollowTheCorpusNumberingAndAreNeverReused)
{
	TempDir dir;
	ClipSpec spec;
	spec.frames = 5;
	writeClip(dir / "clip.mp4", spec);
	if (HasFatalFailure() || IsSkipped())
		return;
	TakeImportOptions options;
	options.recording = dir / "clip.mp4";
	options.transcript = "hello";
	options.id = "clip07";
	auto first = importTake(dir / "c", options);
	ASSERT_TRUE(first) << first.error().message();
	options.id.clear();
	auto second = importTake(dir / "c", options);
	ASSERT_TRUE(second) << second.error().message();
	EXPECT_FALSE(second->createdCorpus);
	EXPECT_EQ(second->id, "clip08");

	// An existing id is refused, and the corpus is as it was.
	options.id = "clip07";
	auto again = importTake(dir / "c", options);
	ASSERT_FALSE(again);
	EXPECT_NE(again.error().message().find("clip07"), std::string::npos)
	        << again.error().message();
	auto corpus = Corpus::open(dir / "c");
	ASSERT_TRUE(corpus);
	EXPECT_EQ(corpus->info().takes, (std::vector<std::string>{ "clip07", "clip08" }));
	EXPECT_EQ(
	        std::distance(fs::directory_iterator(corpus->takesDir()), fs::directory_iterator()),
	        2);
	EXPECT_TRUE(checkCorpus(dir / "c").empty());
}

TEST(TakeImport, NextTakeIdSkipsFoldersAndStartsAtS0001)
{
	TempDir dir;
	auto corpus = Corpus::create(dir / "c", {});
	ASSERT_TRUE(corpus);
	EXPECT_EQ(nextTakeId(*corpus), "s0001");
	fs::create_directories(corpus->takesDir() / "s0001");
	fs::create_directories(corpus->takesDir() / ".s0002.partial");
	EXPECT_EQ(nextTakeId(*corpus), "s0003");
}

// Each refusal names the file and leaves no corpus or take behind.
void expectRefused(const fs::path &corpusDir, const TakeImportOptions &options,
                   const std::string &needle)
{
	auto r = importTake(corpusDir, options);
	ASSERT_FALSE(r) << options.recording.string() << " was imported";
	EXPECT_NE(r.error().message().find(needle), std::string::npos) << r.error().message();
}

TEST(TakeImport, RefusesRecordingsItCannotMakeATakeOf)
{
	TempDir dir;
	ClipSpec silent;
	silent.frames = 5;
	silent.audioRate = 0;
	writeClip(dir / "silent.mp4", silent);
	if (HasFatalFailure() || IsSkipped())
		return;
	TakeImportOptions options;
	options.transcript = "hello";

	options.recording = dir / "silent.mp4";
	expectRefused(dir / "new", options, "silent.mp4: no audio stream");
	EXPECT_FALSE(fs::exists(dir / "new")) << "a corpus was made for a refused recording";

	AudioClip sound{ 16000, 1, std::vector<int16_t>(1600, 0) };
	ASSERT_TRUE(writeWav(dir / "sound.wav", sound));
	options.recording = dir / "sound.wav";
	expectRefused(dir / "new", options, "sound.wav: no video stream");

	options.recording = dir / "missing.mp4";
	expectRefused(dir / "new", options, "missing.mp4: no such file");

	test::writeText(dir / "notes.txt", "not a video");
	options.recording = dir / "notes.txt";
	expectRefused(dir / "new", options, "notes.txt");
	EXPECT_FALSE(fs::exists(dir / "new"));

	// A folder with other things in it is not made a corpus.
	ClipSpec spec;
	spec.frames = 5;
	writeClip(dir / "clip.mp4", spec);
	fs::create_directories(dir / "other");
	test::writeText(dir / "other" / "x.txt", "x");
	options.recording = dir / "clip.mp4";
	expectRefused(dir / "other", options, "not a corpus");
	EXPECT_FALSE(fs::exists(dir / "other" / "corpus.json"));

	options.transcript = " \n";
	expectRefused(dir / "new", options, "transcript is empty");
	options.transcript = "hello";
	options.id = "../escape";
	expectRefused(dir / "new", options, "invalid id");
	EXPECT_FALSE(fs::exists(dir / "new"));

	// An existing corpus of another frame size.
	options.id.clear();
	ClipSpec big;
	big.width = 320;
	big.height = 240;
	big.frames = 5;
	writeClip(dir / "big.mp4", big);
	ASSERT_TRUE(importTake(dir / "c", options));
	options.recording = dir / "big.mp4";
	expectRefused(dir / "c", options, "320x240");
	auto corpus = Corpus::open(dir / "c");
	ASSERT_TRUE(corpus);
	EXPECT_EQ(corpus->info().takes.size(), 1u);
	EXPECT_TRUE(checkCorpus(dir / "c").empty()) << "a refused take left something behind";
}

} // namespace
} // namespace th
