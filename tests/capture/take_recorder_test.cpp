// TakeRecorder: takes recorded from replayed takes (frames and audio as they
// were stored) and from the fake V4L2 camera (its drops, corrupt buffers and
// an unplug), with the take's start and end cut on the frames' times.

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "capture/corpus_check.h"
#include "capture/corpus_layout.h"
#include "capture/source_factory.h"
#include "capture/take_recorder.h"
#include "capture/v4l2_frame_source.h"
#include "capture/video_packet_reader.h"
#include "fake_v4l2_device.h"
#include "platform/frames_csv.h"
#include "platform/wav.h"
#include "synthetic_take.h"

namespace th {
namespace {

using test::SyntheticSpec;
using test::TempDir;

std::vector<std::vector<uint8_t>> packetsOf(const fs::path &avi)
{
	std::vector<std::vector<uint8_t>> out;
	auto reader = VideoPacketReader::open(avi);
	EXPECT_TRUE(reader) << reader.error().message();
	if (!reader)
		return out;
	std::vector<uint8_t> p;
	while (true) {
		Result<bool> got = (*reader)->next(p);
		if (!got || !*got)
			break;
		out.push_back(p);
	}
	return out;
}

// Waits (up to 10 s) for a take that ends by itself.
std::optional<TakeResult> waitForTake(TakeRecorder &recorder)
{
	for (int i = 0; i < 1000; i++) {
		if (std::optional<TakeResult> r = recorder.takeEnded())
			return r;
		std::this_thread::sleep_for(std::chrono::milliseconds(10));
	}
	return std::nullopt;
}

TakeInfo takeInfo(const std::string &id)
{
	TakeInfo info;
	info.id = id;
	info.transcript = "the words of " + id;
	info.source = "test";
	return info;
}

class RecordReplay : public ::testing::Test
{
protected:
	void SetUp() override
	{
		spec_.frames = 40;
		source_ = std::make_unique<Corpus>(test::makeSyntheticCorpus(dir_, spec_, "src"));
		Result<Corpus> dst =
		        Corpus::create(dir_ / "recorded", test::syntheticCorpusInfo(spec_));
		ASSERT_TRUE(dst) << dst.error().message();
		recorded_ = std::make_unique<Corpus>(std::move(*dst));
	}

	std::unique_ptr<TakeRecorder> makeRecorder(RecorderOptions o = {})
	{
		const std::string uri = takeUri(source_->dir(), "src");
		auto video = openFrameSource(uri);
		auto audio = openAudioSource(uri);
		EXPECT_TRUE(video && audio);
		if (!video || !audio)
			return nullptr;
		auto r = TakeRecorder::create(*recorded_, std::move(*video), std::move(*audio), o);
		EXPECT_TRUE(r) << r.error().message();
		return r ? std::move(*r) : nullptr;
	}

	TempDir dir_;
	SyntheticSpec spec_;
	std::unique_ptr<Corpus> source_;
	std::unique_ptr<Corpus> recorded_;
};

TEST_F(RecordReplay, AWholeTakeIsStoredAsDeliveredWithItsAudioFromTheFirstFrame)
{
	std::unique_ptr<TakeRecorder> rec = makeRecorder();
	ASSERT_TRUE(rec);
	// Armed before capture starts, so that the take starts at frame 0.
	ASSERT_TRUE(rec->beginTake(takeInfo("copy")));
	ASSERT_TRUE(rec->start());
	std::optional<TakeResult> r = waitForTake(*rec);
	ASSERT_TRUE(r) << "the take did not end with its source";
	ASSERT_TRUE(r->committed) << r->error;
	EXPECT_EQ(r->frames, 40);
	EXPECT_EQ(r->dropped, 0u);
	rec.reset();

	const fs::path src = source_->takeDir("src");
	const fs::path got = recorded_->takeDir("copy");
	EXPECT_EQ(packetsOf(got / corpus_file::kVideo), packetsOf(src / corpus_file::kVideo));
	EXPECT_EQ(*readFramesCsv(got / corpus_file::kFrames),
	          *readFramesCsv(src / corpus_file::kFrames));
	// The source's audio starts 12 ms (96 samples) before its first frame;
	// the recorded take's starts at the frame.
	Result<TakeInfo> info = recorded_->readTake("copy");
	ASSERT_TRUE(info);
	EXPECT_EQ(info->audioStartNs, spec_.firstFrameNs);
	EXPECT_EQ(info->transcript, "the words of copy");
	Result<AudioClip> srcAudio = readWav(src / corpus_file::kAudio);
	Result<AudioClip> gotAudio = readWav(got / corpus_file::kAudio);
	ASSERT_TRUE(srcAudio && gotAudio);
	const size_t lead = 96;
	ASSERT_EQ(gotAudio->samples.size(), srcAudio->samples.size() - lead);
	EXPECT_TRUE(std::equal(gotAudio->samples.begin(), gotAudio->samples.end(),
	                       srcAudio->samples.begin() + lead));
	EXPECT_TRUE(checkCorpus(recorded_->dir()).empty());
}

// A second consumer that holds the first frame up until the audio has been
// read to its end (a lossless tee in front of a pipeline still starting): all
// of the audio reaches the writer before the first frame does.
class FirstFrameAfterTheAudio : public CaptureMonitor
{
public:
	void frameGrabbed(const CapturedFrame &) override {}
	void frameRead(const Frame &) override
	{
		std::unique_lock lock(mutex_);
		wake_.wait_for(lock, std::chrono::seconds(5), [this] { return audioDone_; });
	}
	void videoLost() override {}
	void videoReopened() override {}
	void videoEnded(const Error *) override {}
	void audioRead(const AudioBlock &) override {}
	void audioEnded(const Error *) override
	{
		{
			std::lock_guard lock(mutex_);
			audioDone_ = true;
		}
		wake_.notify_all();
	}

private:
	std::mutex mutex_;
	std::condition_variable wake_;
	bool audioDone_ = false;
};

TEST_F(RecordReplay, AudioFarAheadOfLateFramesStillStartsTheTakeAtItsFirstFrame)
{
	spec_.frames = 150; // 3 s at 50 fps, more than the second of audio kept ahead of a take
	TempDir other;
	source_ = std::make_unique<Corpus>(test::makeSyntheticCorpus(other, spec_, "long"));
	const std::string uri = takeUri(source_->dir(), "long");
	auto video = openFrameSource(uri);
	auto audio = openAudioSource(uri);
	ASSERT_TRUE(video && audio);
	auto rec = TakeRecorder::create(*recorded_, std::move(*video), std::move(*audio));
	ASSERT_TRUE(rec);
	(*rec)->setMonitor(std::make_shared<FirstFrameAfterTheAudio>());
	ASSERT_TRUE((*rec)->beginTake(takeInfo("late")));
	ASSERT_TRUE((*rec)->start());
	std::optional<TakeResult> r = waitForTake(**rec);
	ASSERT_TRUE(r);
	ASSERT_TRUE(r->committed) << r->error;
	EXPECT_EQ(r->frames, 150);
	(*rec).reset();
	Result<AudioClip> src = readWav(source_->takeDir("long") / corpus_file::kAudio);
	Result<AudioClip> got = readWav(recorded_->takeDir("late") / corpus_file::kAudio);
	ASSERT_TRUE(src && got);
	const size_t lead = 96; // the source's audio starts 12 ms before its first frame
	ASSERT_EQ(got->samples.size(), src->samples.size() - lead);
	EXPECT_TRUE(
	        std::equal(got->samples.begin(), got->samples.end(), src->samples.begin() + lead));
}

TEST_F(RecordReplay, ATakeOfASetLengthEndsByItselfWithItsAudioCutAtTheLastFrame)
{
	std::unique_ptr<TakeRecorder> rec = makeRecorder();
	ASSERT_TRUE(rec);
	ASSERT_TRUE(rec->beginTake(takeInfo("short"), 10));
	ASSERT_TRUE(rec->start());
	std::optional<TakeResult> r = waitForTake(*rec);
	ASSERT_TRUE(r);
	ASSERT_TRUE(r->committed) << r->error;
	EXPECT_EQ(r->frames, 10);
	// 10 frames at 50 fps: 0.2 s, 1600 samples from the first frame's time.
	EXPECT_EQ(r->audioFrames, 1600);
	rec.reset();
	const auto packets = packetsOf(recorded_->takeDir("short") / corpus_file::kVideo);
	const auto source = packetsOf(source_->takeDir("src") / corpus_file::kVideo);
	ASSERT_EQ(packets.size(), 10u);
	EXPECT_TRUE(std::equal(packets.begin(), packets.end(), source.begin()));
	EXPECT_TRUE(checkCorpus(recorded_->dir()).empty());
}

TEST_F(RecordReplay, ADiscardedTakeLeavesNothing)
{
	std::unique_ptr<TakeRecorder> rec = makeRecorder();
	ASSERT_TRUE(rec);
	ASSERT_TRUE(rec->beginTake(takeInfo("redo")));
	EXPECT_FALSE(rec->beginTake(takeInfo("other"))); // one take at a time
	ASSERT_TRUE(rec->start());
	ASSERT_TRUE(rec->discardTake());
	EXPECT_FALSE(fs::exists(recorded_->partialTakeDir("redo")));
	EXPECT_FALSE(fs::exists(recorded_->takeDir("redo")));
	EXPECT_FALSE(rec->endTake()); // nothing to end
	EXPECT_TRUE(recorded_->info().takes.empty());
}

TEST_F(RecordReplay, ATakeEndedBeforeCaptureStartsIsDroppedAtOnce)
{
	std::unique_ptr<TakeRecorder> rec = makeRecorder();
	ASSERT_TRUE(rec);
	ASSERT_TRUE(rec->beginTake(takeInfo("early")));
	Result<TakeResult> r = rec->endTake();
	ASSERT_TRUE(r);
	EXPECT_FALSE(r->committed);
	EXPECT_FALSE(fs::exists(recorded_->partialTakeDir("early")));
}

TEST_F(RecordReplay, ASourceOfAnotherFormatIsRefused)
{
	CorpusInfo other = test::syntheticCorpusInfo(spec_);
	other.width = 320;
	Result<Corpus> c = Corpus::create(dir_ / "other", other);
	ASSERT_TRUE(c);
	const std::string uri = takeUri(source_->dir(), "src");
	auto video = openFrameSource(uri);
	auto audio = openAudioSource(uri);
	ASSERT_TRUE(video && audio);
	auto r = TakeRecorder::create(*c, std::move(*video), std::move(*audio));
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("64x48"), std::string::npos) << r.error().message();
}

// The fake camera: drops, a corrupt buffer and an unplug while recording.
// A silent 320x240 corpus at 30 fps in `dir`, and a recorder on the fake
// camera (paced, its pattern) into it.
Result<std::unique_ptr<TakeRecorder>> recordFake(test::FakeV4l2Device &fake, const TempDir &dir,
                                                 std::unique_ptr<Corpus> &corpus)
{
	CorpusInfo ci;
	ci.width = 320;
	ci.height = 240;
	ci.fps = 30;
	ci.audioRate = 0;
	Result<Corpus> c = Corpus::create(dir / "c", ci);
	if (!c)
		return c.error();
	corpus = std::make_unique<Corpus>(std::move(*c));
	fake.setPaced(true);
	V4l2Options o;
	o.width = 320;
	o.height = 240;
	o.fps = 30;
	o.timeoutMs = 200;
	auto video = V4l2FrameSource::open(fake, "/dev/video0", o, "v4l2:/dev/video0");
	if (!video)
		return video.error();
	RecorderOptions ro;
	ro.reopenTimeoutMs = 200;
	return TakeRecorder::create(*corpus, std::move(*video), nullptr, ro);
}

TEST(RecordCamera, DropsAndCorruptBuffersAreCountedAndAnUnplugIsReopened)
{
	TempDir dir;
	test::FakeV4l2Device fake;
	std::unique_ptr<Corpus> corpus;
	auto rec = recordFake(fake, dir, corpus);
	ASSERT_TRUE(rec) << rec.error().message();
	ASSERT_TRUE((*rec)->beginTake(takeInfo("cam")));
	ASSERT_TRUE((*rec)->start());
	auto waitFrames = [&](uint64_t n) {
		for (int i = 0; i < 500 && (*rec)->stats().frames < n; i++)
			std::this_thread::sleep_for(std::chrono::milliseconds(10));
		return (*rec)->stats().frames >= n;
	};
	ASSERT_TRUE(waitFrames(5));
	fake.dropFrames(3);
	fake.corruptNext();
	// Frames after the gap, counted from now (a loaded machine may have
	// captured many more than 5 already): the gap is seen before the unplug,
	// after which the device's sequence starts again.
	ASSERT_TRUE(waitFrames((*rec)->stats().frames + 3));
	EXPECT_EQ((*rec)->stats().dropped, 4u);
	fake.vanish();
	for (int i = 0; i < 200 && (*rec)->stats().deviceLost == 0; i++)
		std::this_thread::sleep_for(std::chrono::milliseconds(10));
	fake.comeBack();
	const uint64_t before = (*rec)->stats().frames;
	ASSERT_TRUE(waitFrames(before + 5));
	Result<TakeResult> r = (*rec)->endTake();
	ASSERT_TRUE(r) << r.error().message();
	ASSERT_TRUE(r->committed) << r->error;
	const RecorderStats s = (*rec)->stats();
	// The corrupt buffer is skipped, so it is missing from the sequence too.
	EXPECT_EQ(s.dropped, 4u);
	EXPECT_EQ(s.corrupt, 1u);
	EXPECT_EQ(s.deviceLost, 1u);
	EXPECT_FALSE(s.sourceLost);
	EXPECT_EQ(r->dropped, 4u);
	// 5, then 3 after the gap, then 5 after the reopen: every frame is the take's.
	EXPECT_GE(r->frames, 13);
	(*rec).reset();
	EXPECT_TRUE(checkCorpus(corpus->dir()).empty());
	// The frames' times come from the device and keep the unplug's gap.
	Result<std::vector<int64_t>> times = readFramesCsv(corpus->takeDir("cam") / "frames.csv");
	ASSERT_TRUE(times);
	int64_t widest = 0;
	for (size_t i = 1; i < times->size(); i++)
		widest = std::max(widest, (*times)[i] - (*times)[i - 1]);
	EXPECT_GT(widest, 100'000'000); // the camera was gone for longer than 100 ms
}

// A take may start in the past (a take started by speech begins just
// before it): its first frame is the first kept frame at or after the time.
TEST(RecordCamera, ATakeStartsAtAPastTimeFromTheFramesKept)
{
	TempDir dir;
	test::FakeV4l2Device fake;
	std::unique_ptr<Corpus> corpus;
	auto rec = recordFake(fake, dir, corpus);
	ASSERT_TRUE(rec) << rec.error().message();
	ASSERT_TRUE((*rec)->start());
	for (int i = 0; i < 500 && (*rec)->stats().frames < 20; i++)
		std::this_thread::sleep_for(std::chrono::milliseconds(10));
	ASSERT_GE((*rec)->stats().frames, 20u);
	timespec now{};
	clock_gettime(CLOCK_MONOTONIC, &now);
	const int64_t startAt = now.tv_sec * 1'000'000'000LL + now.tv_nsec - 300'000'000;
	ASSERT_TRUE((*rec)->beginTake(takeInfo("past"), 0, startAt));
	const uint64_t before = (*rec)->stats().frames;
	for (int i = 0; i < 500 && (*rec)->stats().frames < before + 3; i++)
		std::this_thread::sleep_for(std::chrono::milliseconds(10));
	Result<TakeResult> r = (*rec)->endTake();
	ASSERT_TRUE(r && r->committed) << (r ? r->error : r.error().message());
	EXPECT_GE(r->frames, 10); // 300 ms in the past and three frames on, at 30 fps
	(*rec).reset();
	Result<std::vector<int64_t>> times = readFramesCsv(corpus->takeDir("past") / "frames.csv");
	ASSERT_TRUE(times && !times->empty());
	EXPECT_GE(times->front(), startAt);
	EXPECT_LT(times->front(), startAt + 34'000'000); // the first frame at or after it
}

} // namespace
} // namespace th

namespace th {
namespace {

// A camera that delivers broken payloads without flagging them: each is
// skipped and counted, and neither this take nor the next is harmed.
TEST(RecordCamera, UnflaggedBrokenFramesAreSkippedAndTakesGoOn)
{
	TempDir dir;
	test::FakeV4l2Device fake;
	const cv::Mat image(240, 320, CV_8UC3, cv::Scalar(40, 90, 160));
	fake.setFrames(V4L2_PIX_FMT_MJPEG,
	               { test::toJpeg(image), std::vector<uint8_t>(900, 0x55) });
	std::unique_ptr<Corpus> corpus;
	auto rec = recordFake(fake, dir, corpus);
	ASSERT_TRUE(rec) << rec.error().message();
	ASSERT_TRUE((*rec)->beginTake(takeInfo("one"), 5));
	ASSERT_TRUE((*rec)->start());
	std::optional<TakeResult> first = waitForTake(**rec);
	ASSERT_TRUE(first);
	EXPECT_TRUE(first->committed && first->error.empty()) << first->error;
	EXPECT_EQ(first->frames, 5);
	ASSERT_TRUE((*rec)->beginTake(takeInfo("two"), 5));
	std::optional<TakeResult> second = waitForTake(**rec);
	ASSERT_TRUE(second);
	EXPECT_TRUE(second->committed && second->error.empty()) << second->error;
	EXPECT_EQ(second->frames, 5);
	EXPECT_GE((*rec)->stats().corrupt, 8u);
	(*rec).reset();
	EXPECT_TRUE(checkCorpus(corpus->dir()).empty());
}

} // namespace
} // namespace th
