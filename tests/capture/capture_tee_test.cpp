// CaptureTee: a recorder's capture served again to a second consumer. Newest
// wins (drops counted) or lossless; audio split across reads and a consumer's
// overrun counted as lost frames; the end, a lost camera and its reopening;
// grabbed bytes copied into the tee's own buffers. Then through a TakeRecorder:
// the consumer sees the frames and samples the take stores.

#include <atomic>
#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "capture/capture_tee.h"
#include "capture/corpus_layout.h"
#include "capture/source_factory.h"
#include "capture/take_recorder.h"
#include "capture/v4l2_frame_source.h"
#include "fake_v4l2_device.h"
#include "platform/clock.h"
#include "platform/frames_csv.h"
#include "platform/wav.h"
#include "synthetic_take.h"

namespace th {
namespace {

using namespace std::chrono_literals;

FrameFormat format64()
{
	return FrameFormat{ 64, 48, 25, "BGR3" };
}

Frame frameNumber(int64_t i)
{
	Frame f;
	f.image = cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(static_cast<double>(i % 256)));
	f.index = i;
	f.timestampNs = 1'000'000'000 + i * 40'000'000;
	f.clock = FrameClock::Monotonic;
	f.sequence = i;
	return f;
}

AudioBlock audioBlock(int64_t first, size_t frames)
{
	AudioBlock b;
	for (size_t k = 0; k < frames; ++k)
		b.samples.push_back(
		        static_cast<int16_t>((first + static_cast<int64_t>(k)) % 30000));
	b.firstFrame = first;
	b.timestampNs = first * 125'000; // 8 kHz
	b.clock = AudioClock::Monotonic;
	return b;
}

TEST(CaptureTee, ASlowConsumerSeesTheNewestFramesAndTheRestAreCounted)
{
	auto tee = std::make_shared<CaptureTee>(format64(), "test:video", false, AudioFormat{}, "",
	                                        TeeOptions{ .frames = 2 });
	std::unique_ptr<FrameSource> src = CaptureTee::frameSource(tee);
	for (int64_t i = 0; i < 6; ++i)
		tee->frameRead(frameNumber(i));
	Frame f;
	ASSERT_TRUE(*src->read(f));
	EXPECT_EQ(f.index, 4);
	EXPECT_EQ(f.timestampNs, frameNumber(4).timestampNs);
	EXPECT_EQ(f.image.at<cv::Vec3b>(10, 10)[0], 4);
	ASSERT_TRUE(*src->read(f));
	EXPECT_EQ(f.index, 5);
	EXPECT_EQ(tee->droppedFrames(), 4u);
	tee->videoEnded(nullptr);
	Result<bool> end = src->read(f);
	ASSERT_TRUE(end);
	EXPECT_FALSE(*end);
	EXPECT_EQ(CaptureTee::audioSource(tee), nullptr); // no audio format
}

TEST(CaptureTee, ALosslessTeeDeliversEveryFrameInOrder)
{
	TeeOptions o;
	o.lossless = true;
	auto tee =
	        std::make_shared<CaptureTee>(format64(), "test:video", false, AudioFormat{}, "", o);
	std::unique_ptr<FrameSource> src = CaptureTee::frameSource(tee);
	std::thread producer([&tee] {
		for (int64_t i = 0; i < 100; ++i)
			tee->frameRead(frameNumber(i));
		tee->videoEnded(nullptr);
	});
	Frame f;
	int64_t expected = 0;
	for (;;) {
		Result<bool> got = src->read(f);
		ASSERT_TRUE(got) << got.error().message();
		if (!*got)
			break;
		EXPECT_EQ(f.index, expected);
		EXPECT_EQ(f.image.at<cv::Vec3b>(0, 0)[0], expected % 256);
		++expected;
	}
	producer.join();
	EXPECT_EQ(expected, 100);
	EXPECT_EQ(tee->droppedFrames(), 0u);
}

// A grabbing consumer that keeps the frames it takes releases no slot; taking
// them must still wake a lossless recorder that waits for room. (Found as a
// camera test that failed under load: the recorder slept on a full queue
// that the consumer had emptied.)
TEST(CaptureTee, TakingFramesWakesALosslessRecorderEvenWhenTheyAreKept)
{
	struct Bytes : FrameBuffer {
		std::vector<uint8_t> b{ 0xFF, 0xD8, 0xFF, 0xD9 };
		std::span<const uint8_t> bytes() const override { return b; }
	};
	TeeOptions o;
	o.lossless = true;
	o.frames = 2;
	auto tee = std::make_shared<CaptureTee>(FrameFormat{ 64, 48, 25, "MJPG" }, "test:video",
	                                        true, AudioFormat{}, "", o);
	std::unique_ptr<FrameSource> src = CaptureTee::frameSource(tee);
	std::atomic<int> given{ 0 };
	std::thread recorder([&] {
		for (int64_t i = 0; i < 4; ++i) {
			CapturedFrame f;
			f.buffer = std::make_shared<Bytes>();
			f.width = 64;
			f.height = 48;
			f.pixelFormat = "MJPG";
			f.sequence = i;
			f.index = i;
			tee->frameGrabbed(f); // the third waits: two are pending
			++given;
		}
	});
	// Let the recorder fill the queue and wait before the consumer comes.
	for (int i = 0; i < 200 && given < 2; ++i)
		std::this_thread::sleep_for(5ms);
	std::this_thread::sleep_for(20ms);
	ASSERT_EQ(given, 2);
	std::vector<CapturedFrame> kept;
	for (int64_t i = 0; i < 4; ++i) {
		Result<CapturedFrame> g = src->grab(2000);
		ASSERT_TRUE(g) << "frame " << i << ": " << g.error().message();
		EXPECT_EQ(g->sequence, i);
		kept.push_back(*g);
	}
	recorder.join();
	EXPECT_EQ(tee->droppedFrames(), 0u);
	tee->close();
}

TEST(CaptureTee, ClosingReleasesARecorderWaitingOnALosslessTee)
{
	TeeOptions o;
	o.lossless = true;
	o.frames = 1;
	auto tee = std::make_shared<CaptureTee>(format64(), "test:video", false,
	                                        AudioFormat{ 8000, 1 }, "test:audio", o);
	std::thread producer([&tee] {
		for (int64_t i = 0; i < 10; ++i)
			tee->frameRead(frameNumber(i)); // blocks from the second frame on
		for (int64_t i = 0; i < 1000; ++i)
			tee->audioRead(audioBlock(i * 80, 80));
	});
	std::this_thread::sleep_for(50ms);
	tee->close(); // the consumer is gone: nothing waits for it any more
	producer.join();
}

TEST(CaptureTee, AudioIsSplitToTheReadersBlocksAndAnOverrunIsCountedAsLostFrames)
{
	TeeOptions o;
	o.audioBlocks = 4;
	auto tee = std::make_shared<CaptureTee>(format64(), "test:video", false,
	                                        AudioFormat{ 8000, 1 }, "test:audio", o);
	std::unique_ptr<AudioSource> src = CaptureTee::audioSource(tee);
	ASSERT_TRUE(src);
	EXPECT_EQ(src->format().sampleRate, 8000);
	tee->audioRead(audioBlock(0, 160));
	AudioBlock b;
	ASSERT_TRUE(*src->read(b, 100));
	EXPECT_EQ(b.samples.size(), 100u);
	EXPECT_EQ(b.firstFrame, 0);
	ASSERT_TRUE(*src->read(b, 100));
	EXPECT_EQ(b.samples.size(), 60u);
	EXPECT_EQ(b.firstFrame, 100);
	EXPECT_EQ(b.timestampNs, 100 * 125'000);
	EXPECT_EQ(b.samples.front(), 100);

	// Six blocks for room for four: the last two are lost to the consumer,
	// and the next block it gets says so.
	for (int64_t i = 0; i < 6; ++i)
		tee->audioRead(audioBlock(160 + i * 80, 80));
	for (int i = 0; i < 4; ++i) {
		ASSERT_TRUE(*src->read(b, 80));
		EXPECT_EQ(b.firstFrame, 160 + i * 80);
		EXPECT_EQ(b.lostFrames, 0);
	}
	tee->audioRead(audioBlock(160 + 6 * 80, 80));
	ASSERT_TRUE(*src->read(b, 80));
	EXPECT_EQ(b.firstFrame, 160 + 6 * 80);
	EXPECT_EQ(b.lostFrames, 160);
	EXPECT_EQ(tee->lostAudioFrames(), 160);

	// A wait with a deadline ends; an interrupt ends a wait; the end ends reads.
	Result<bool> none = src->readUntil(b, 80, monotonicNs() + 20'000'000);
	ASSERT_FALSE(none);
	EXPECT_EQ(none.error().code(), ErrorCode::Timeout);
	src->interrupt();
	none = src->read(b, 80);
	ASSERT_FALSE(none);
	EXPECT_EQ(none.error().code(), ErrorCode::Timeout);
	tee->audioEnded(nullptr);
	Result<bool> end = src->read(b, 80);
	ASSERT_TRUE(end);
	EXPECT_FALSE(*end);
}

TEST(CaptureTee, ALostCameraIsReportedOnceAndReopenWaitsForTheRecorder)
{
	auto tee = std::make_shared<CaptureTee>(format64(), "test:video", false, AudioFormat{}, "",
	                                        TeeOptions{});
	std::unique_ptr<FrameSource> src = CaptureTee::frameSource(tee);
	tee->videoLost();
	Frame f;
	Result<bool> lost = src->read(f);
	ASSERT_FALSE(lost);
	EXPECT_EQ(lost.error().code(), ErrorCode::DeviceLost);
	Status notYet = src->reopen(20);
	ASSERT_FALSE(notYet);
	EXPECT_EQ(notYet.error().code(), ErrorCode::Timeout);
	std::thread back([&tee] {
		std::this_thread::sleep_for(30ms);
		tee->videoReopened();
		tee->frameRead(frameNumber(7));
	});
	EXPECT_TRUE(src->reopen(2000));
	back.join();
	ASSERT_TRUE(*src->read(f));
	EXPECT_EQ(f.index, 7);

	// Lost for good: reopen gives up.
	tee->videoLost();
	ASSERT_FALSE(src->read(f));
	const Error fault{ ErrorCode::Device, "test:video: gone" };
	tee->videoEnded(&fault);
	Status gaveUp = src->reopen(1000);
	ASSERT_FALSE(gaveUp);
	EXPECT_EQ(gaveUp.error().code(), ErrorCode::Unsupported);
}

// A recorder on the fake camera, and the tee's consumer grabbing beside it:
// the consumer's bytes are the take's, its buffers its own.
TEST(CaptureTee, BesideARecorderOnACameraTheConsumerGrabsTheBytesTheTakeStores)
{
	test::TempDir dir;
	test::FakeV4l2Device fake;
	fake.setPaced(true);
	CorpusInfo ci;
	ci.width = 320;
	ci.height = 240;
	ci.fps = 30;
	ci.audioRate = 0;
	Result<Corpus> corpus = Corpus::create(dir / "c", ci);
	ASSERT_TRUE(corpus);
	V4l2Options vo;
	vo.width = 320;
	vo.height = 240;
	vo.fps = 30;
	vo.timeoutMs = 200;
	auto video = V4l2FrameSource::open(fake, "/dev/video0", vo, "v4l2:/dev/video0");
	ASSERT_TRUE(video) << video.error().message();
	const FrameFormat format = (*video)->format();
	TeeOptions o;
	o.lossless = true; // the test's consumer is slower than a camera
	auto tee = std::make_shared<CaptureTee>(format, "v4l2:/dev/video0", true, AudioFormat{}, "",
	                                        o);
	auto rec = TakeRecorder::create(*corpus, std::move(*video), nullptr);
	ASSERT_TRUE(rec);
	(*rec)->setMonitor(tee);
	std::unique_ptr<FrameSource> src = CaptureTee::frameSource(tee);
	ASSERT_TRUE(src->grabs());
	TakeInfo info;
	info.id = "cam";
	info.transcript = "words";
	ASSERT_TRUE((*rec)->beginTake(info, 12));
	ASSERT_TRUE((*rec)->start());
	std::vector<std::vector<uint8_t>> seen;
	std::vector<int64_t> times;
	std::vector<CapturedFrame> held; // held past the next grabs: the tee's buffers
	while (seen.size() < 20) {
		Result<CapturedFrame> g = src->grab(2000);
		ASSERT_TRUE(g) << g.error().message();
		EXPECT_EQ(g->pixelFormat, "MJPG");
		seen.emplace_back(g->bytes().begin(), g->bytes().end());
		times.push_back(g->timestampNs);
		if (held.size() < 2)
			held.push_back(*g);
	}
	held.clear();
	std::optional<TakeResult> r;
	for (int i = 0; i < 500 && !r; ++i) {
		r = (*rec)->takeEnded();
		std::this_thread::sleep_for(10ms);
	}
	ASSERT_TRUE(r);
	ASSERT_TRUE(r->committed) << r->error;
	tee->close();
	(*rec)->stop();
	Result<std::vector<int64_t>> stored = readFramesCsv(corpus->takeDir("cam") / "frames.csv");
	ASSERT_TRUE(stored);
	ASSERT_EQ(stored->size(), 12u);
	// The take's frames are among those the consumer saw, in order, as bytes.
	auto first = std::find(times.begin(), times.end(), stored->front());
	ASSERT_NE(first, times.end());
	ASSERT_LE(static_cast<size_t>(first - times.begin()) + 12, times.size());
	EXPECT_TRUE(std::equal(stored->begin(), stored->end(), first));
	EXPECT_EQ(tee->droppedFrames(), 0u);
	for (const std::vector<uint8_t> &jpeg : seen)
		EXPECT_TRUE(jpeg.size() > 2 && jpeg[0] == 0xFF && jpeg[1] == 0xD8);
}

} // namespace
} // namespace th
