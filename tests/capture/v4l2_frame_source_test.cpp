// The V4L2 backend's real negotiation, streaming and fault handling, against
// the fake device (this machine has no /dev/video*).

#include <algorithm>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "capture/frame_decoder.h"
#include "capture/source_factory.h"
#include "capture/v4l2_frame_source.h"
#include "fake_v4l2_device.h"

namespace th {
namespace {

using test::FakeV4l2Device;

Result<std::unique_ptr<V4l2FrameSource>> openFake(FakeV4l2Device &fake, V4l2Options o = {})
{
	return V4l2FrameSource::open(fake, "/dev/video0", o, "v4l2:/dev/video0");
}

class V4l2Formats : public ::testing::TestWithParam<const char *>
{
};

TEST_P(V4l2Formats, NegotiatesTheNearestSizeAndRateAndStreams)
{
	FakeV4l2Device fake;
	V4l2Options o;
	o.pixelFormat = GetParam();
	o.width = 600;
	o.height = 470;
	o.fps = 25;
	auto s = openFake(fake, o);
	ASSERT_TRUE(s) << s.error().message();
	EXPECT_EQ((*s)->format().width, 640);
	EXPECT_EQ((*s)->format().height, 480);
	EXPECT_DOUBLE_EQ((*s)->format().fps, 30);
	EXPECT_EQ((*s)->format().pixelFormat, GetParam());
	EXPECT_GE((*s)->bufferCount(), 4);

	FrameDecoder decoder;
	cv::Mat bgr;
	int64_t previous = 0;
	for (int i = 0; i < 10; i++) {
		Result<CapturedFrame> f = (*s)->grab();
		ASSERT_TRUE(f) << f.error().message();
		EXPECT_EQ(f->pixelFormat, GetParam());
		EXPECT_EQ(f->sequence, i);
		EXPECT_EQ(f->index, i);
		EXPECT_EQ(f->clock, FrameClock::Monotonic);
		EXPECT_FALSE(f->discontinuity);
		if (i > 0) {
			EXPECT_NEAR(f->timestampNs - previous, 33333333, 1000);
		}
		previous = f->timestampNs;
		ASSERT_TRUE(decoder.decode(*f, bgr));
		ASSERT_EQ(bgr.cols, 640);
		ASSERT_EQ(bgr.rows, 480);
		// The fake's pattern: a light square on a blue-grey ground.
		EXPECT_NEAR(bgr.at<cv::Vec3b>(10, 10)[2], 120, 8);
	}
	EXPECT_EQ((*s)->stats().frames, 10);
	EXPECT_EQ((*s)->stats().droppedFrames, 0);
}

INSTANTIATE_TEST_SUITE_P(V4l2FrameSource, V4l2Formats, ::testing::Values("MJPG", "YUYV", "NV12"));

TEST(V4l2FrameSource, RefusesADeviceThatCannotStreamOrLacksTheFormat)
{
	FakeV4l2Device fake;
	fake.setCapabilities(V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_READWRITE);
	auto s = openFake(fake);
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::Unsupported);
	EXPECT_NE(s.error().message().find("/dev/video0"), std::string::npos);
	EXPECT_NE(s.error().message().find("stream"), std::string::npos);

	FakeV4l2Device yuyvOnly;
	yuyvOnly.setModes({ { V4L2_PIX_FMT_YUYV, { { 640, 480 } }, { 30 } } });
	s = openFake(yuyvOnly);
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::Unsupported);
	EXPECT_NE(s.error().message().find("offers: YUYV"), std::string::npos)
	        << s.error().message();
}

TEST(V4l2FrameSource, NegotiatesWithinAStepwiseSizeRange)
{
	FakeV4l2Device fake;
	// 160x120 to 1288x970 in steps of 16 (1288 and 970 themselves are off the grid).
	fake.setModes({ { V4L2_PIX_FMT_YUYV, { { 160, 120 }, { 1288, 970 } }, { 30 }, 16 } });
	V4l2Options o;
	o.pixelFormat = "YUYV";
	o.width = 650;
	o.height = 2000;
	auto s = openFake(fake, o);
	ASSERT_TRUE(s) << s.error().message();
	EXPECT_EQ((*s)->format().width, 656);  // 650 snapped to the nearest step
	EXPECT_EQ((*s)->format().height, 968); // clamped to the largest size on the grid
	Result<CapturedFrame> f = (*s)->grab();
	ASSERT_TRUE(f) << f.error().message();
	EXPECT_EQ(f->width, 656);
	EXPECT_EQ(f->bytesPerLine, 656 * 2);
}

TEST(V4l2FrameSource, ReadDeliversTheDevicesJpegBytesAndTheDecodedImage)
{
	FakeV4l2Device fake;
	cv::Mat img(480, 640, CV_8UC3, cv::Scalar(20, 200, 90));
	const std::vector<uint8_t> jpeg = test::toJpeg(img);
	fake.setFrames(V4L2_PIX_FMT_MJPEG, { jpeg });
	auto s = openFake(fake);
	ASSERT_TRUE(s) << s.error().message();
	Frame frame;
	for (int i = 0; i < 3; i++) {
		Result<bool> got = (*s)->read(frame);
		ASSERT_TRUE(got) << got.error().message();
		ASSERT_TRUE(*got);
		EXPECT_EQ(frame.encoded, jpeg);
		EXPECT_EQ(frame.sequence, i);
		EXPECT_EQ(frame.clock, FrameClock::Monotonic);
		EXPECT_NEAR(frame.image.at<cv::Vec3b>(240, 320)[1], 200, 4);
	}
}

TEST(V4l2FrameSource, BuffersReturnToTheDriverWhenTheLastHolderLetsGo)
{
	FakeV4l2Device fake;
	auto s = openFake(fake);
	ASSERT_TRUE(s) << s.error().message();
	const int n = (*s)->bufferCount();
	std::vector<CapturedFrame> held;
	for (int i = 0; i < n; i++) {
		Result<CapturedFrame> f = (*s)->grab();
		ASSERT_TRUE(f) << f.error().message();
		held.push_back(*f);
	}
	EXPECT_EQ(fake.queuedBuffers(), 0);
	// Every buffer is held: no frame can come.
	Result<CapturedFrame> none = (*s)->grab(20);
	ASSERT_FALSE(none);
	EXPECT_EQ(none.error().code(), ErrorCode::Timeout);

	// A copy keeps the buffer; the last release, on another thread, re-queues it.
	CapturedFrame copy = held[0];
	held[0] = {};
	EXPECT_EQ(fake.queuedBuffers(), 0);
	std::thread([frame = std::move(copy)]() mutable { frame = {}; }).join();
	EXPECT_EQ(fake.queuedBuffers(), 1);
	Result<CapturedFrame> next = (*s)->grab();
	ASSERT_TRUE(next) << next.error().message();
	EXPECT_EQ(next->sequence, n);

	// Frames may outlive their source; their bytes stay readable.
	const std::vector<uint8_t> before(held[1].bytes().begin(), held[1].bytes().end());
	s = Error{ ErrorCode::Internal, "closed" };
	EXPECT_EQ(std::vector<uint8_t>(held[1].bytes().begin(), held[1].bytes().end()), before);
	held.clear();
	next = Error{ ErrorCode::Internal, "released" };
	EXPECT_EQ(fake.openHandles(), 0);
}

TEST(V4l2FrameSource, CountsDroppedFramesFromSequenceGaps)
{
	FakeV4l2Device fake;
	auto s = openFake(fake);
	ASSERT_TRUE(s) << s.error().message();
	ASSERT_TRUE((*s)->grab());
	fake.dropFrames(3);
	Result<CapturedFrame> f = (*s)->grab();
	ASSERT_TRUE(f);
	EXPECT_EQ(f->sequence, 4);
	fake.dropFrames(2);
	ASSERT_TRUE((*s)->grab());
	EXPECT_EQ((*s)->stats().droppedFrames, 5);
	EXPECT_EQ((*s)->stats().frames, 3);
}

TEST(V4l2FrameSource, SkipsAndCountsACorruptBuffer)
{
	FakeV4l2Device fake;
	auto s = openFake(fake);
	ASSERT_TRUE(s) << s.error().message();
	fake.corruptNext();
	Result<CapturedFrame> f = (*s)->grab();
	ASSERT_FALSE(f);
	EXPECT_EQ(f.error().code(), ErrorCode::Transient);
	EXPECT_TRUE(isPassingFault(f.error().code()));
	EXPECT_EQ((*s)->stats().corruptBuffers, 1);
	// The flagged buffer went back to the driver and streaming carries on.
	f = (*s)->grab();
	ASSERT_TRUE(f) << f.error().message();
	EXPECT_EQ(f->sequence, 1);
	f = Error{ ErrorCode::Internal, "released" };

	// read() steps over it.
	fake.corruptNext();
	Frame frame;
	Result<bool> got = (*s)->read(frame);
	ASSERT_TRUE(got) << got.error().message();
	EXPECT_EQ(frame.sequence, 3);
	EXPECT_EQ((*s)->stats().corruptBuffers, 2);
}

TEST(V4l2FrameSource, ReadGivesUpOnACameraThatDeliversOnlyBadFrames)
{
	// Every frame arrives on time, so no timeout would ever end the loop.
	FakeV4l2Device fake;
	auto s = openFake(fake);
	ASSERT_TRUE(s) << s.error().message();
	fake.corruptNext(1000);
	Frame frame;
	Result<bool> got = (*s)->read(frame);
	ASSERT_FALSE(got);
	EXPECT_EQ(got.error().code(), ErrorCode::Corrupt);
	EXPECT_NE(got.error().message().find(" bad frames in a row"), std::string::npos)
	        << got.error().message();
	// A second's worth at the negotiated rate, and at least 30.
	EXPECT_EQ((*s)->stats().corruptBuffers,
	          std::max<int64_t>(30, static_cast<int64_t>((*s)->format().fps)));
}

TEST(V4l2FrameSource, AStallEndsInATimeoutAndStreamingResumes)
{
	FakeV4l2Device fake;
	auto s = openFake(fake);
	ASSERT_TRUE(s) << s.error().message();
	fake.setStalled(true);
	Result<CapturedFrame> f = (*s)->grab(30);
	ASSERT_FALSE(f);
	EXPECT_EQ(f.error().code(), ErrorCode::Timeout);
	EXPECT_EQ((*s)->stats().timeouts, 1);
	fake.setStalled(false);
	f = (*s)->grab();
	ASSERT_TRUE(f) << f.error().message();
	EXPECT_EQ(f->sequence, 0);
}

TEST(V4l2FrameSource, InterruptEndsABlockedGrabFromAnotherThread)
{
	FakeV4l2Device fake;
	auto s = openFake(fake);
	ASSERT_TRUE(s) << s.error().message();
	fake.setStalled(true);
	V4l2FrameSource &source = **s;
	// The next grab, when nothing is waiting yet.
	source.interrupt();
	Result<CapturedFrame> f = source.grab(600000);
	ASSERT_FALSE(f);
	EXPECT_NE(f.error().message().find("interrupted"), std::string::npos);
	// A grab already blocked: without the interrupt it would wait ten minutes.
	std::thread grabber([&] { f = source.grab(600000); });
	while (fake.queuedBuffers() == 0)
		std::this_thread::yield();
	source.interrupt();
	grabber.join();
	ASSERT_FALSE(f);
	EXPECT_EQ(f.error().code(), ErrorCode::Timeout);
	EXPECT_NE(f.error().message().find("interrupted"), std::string::npos);
}

TEST(V4l2FrameSource, AnUnpluggedDeviceIsReportedAndReopened)
{
	FakeV4l2Device fake;
	auto s = openFake(fake);
	ASSERT_TRUE(s) << s.error().message();
	Result<CapturedFrame> held = (*s)->grab();
	ASSERT_TRUE(held);
	ASSERT_TRUE((*s)->grab());
	fake.vanish();
	Result<CapturedFrame> f = (*s)->grab();
	ASSERT_FALSE(f);
	EXPECT_EQ(f.error().code(), ErrorCode::DeviceLost);
	EXPECT_FALSE(isPassingFault(f.error().code()));
	// It stays lost until reopened; reopening fails while the device is gone.
	f = (*s)->grab();
	ASSERT_FALSE(f);
	EXPECT_EQ(f.error().code(), ErrorCode::DeviceLost);
	Status st = (*s)->reopen(30);
	ASSERT_FALSE(st);
	EXPECT_EQ(st.error().code(), ErrorCode::DeviceLost);
	EXPECT_EQ((*s)->stats().deviceLosses, 1);

	// A frame from before the loss is still readable, and its release is harmless.
	EXPECT_FALSE(held->bytes().empty());
	held = Error{ ErrorCode::Internal, "released" };

	fake.comeBack();
	st = (*s)->reopen(1000);
	ASSERT_TRUE(st) << st.error().message();
	f = (*s)->grab();
	ASSERT_TRUE(f) << f.error().message();
	EXPECT_TRUE(f->discontinuity);
	EXPECT_EQ(f->sequence, 0);
	EXPECT_EQ(f->index, 2);
	f = (*s)->grab();
	ASSERT_TRUE(f);
	EXPECT_FALSE(f->discontinuity);
	EXPECT_EQ((*s)->stats().reopens, 1);
	EXPECT_EQ((*s)->stats().droppedFrames, 0);
}

TEST(V4l2FrameSource, AnUnplugDuringABlockedGrabEndsIt)
{
	FakeV4l2Device fake;
	auto s = openFake(fake);
	ASSERT_TRUE(s) << s.error().message();
	fake.setStalled(true);
	V4l2FrameSource &source = **s;
	Result<CapturedFrame> f = Error{ ErrorCode::Internal, "not run" };
	std::thread grabber([&] { f = source.grab(600000); });
	fake.vanish();
	grabber.join();
	ASSERT_FALSE(f);
	EXPECT_EQ(f.error().code(), ErrorCode::DeviceLost);
}

TEST(V4l2FrameSource, LocksExposureGainAndWhiteBalanceAfterSettling)
{
	FakeV4l2Device fake;
	V4l2Options o;
	o.lockExposureSeconds = 0.2; // frame 6 at 30 fps
	auto s = openFake(fake, o);
	ASSERT_TRUE(s) << s.error().message();
	for (int i = 0; i < 6; i++)
		ASSERT_TRUE((*s)->grab());
	EXPECT_FALSE((*s)->stats().exposureLocked);
	EXPECT_NE(fake.control(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_MANUAL);
	ASSERT_TRUE((*s)->grab());
	EXPECT_TRUE((*s)->stats().exposureLocked);
	EXPECT_EQ(fake.control(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_MANUAL);
	EXPECT_EQ(fake.control(V4L2_CID_AUTOGAIN), 0);
	EXPECT_EQ(fake.control(V4L2_CID_AUTO_WHITE_BALANCE), 0);
	// The values the automatic control had reached stay put.
	const int32_t exposure = fake.control(V4L2_CID_EXPOSURE_ABSOLUTE);
	EXPECT_EQ(exposure, 156 + 7);
	const int32_t gain = fake.control(V4L2_CID_GAIN);
	for (int i = 0; i < 5; i++)
		ASSERT_TRUE((*s)->grab());
	EXPECT_EQ(fake.control(V4L2_CID_EXPOSURE_ABSOLUTE), exposure);
	EXPECT_EQ(fake.control(V4L2_CID_GAIN), gain);

	// A reopened camera starts in automatic mode; the lock is applied again.
	fake.vanish();
	ASSERT_FALSE((*s)->grab());
	fake.comeBack();
	ASSERT_EQ(fake.control(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_APERTURE_PRIORITY);
	ASSERT_TRUE((*s)->reopen(1000));
	EXPECT_EQ(fake.control(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_MANUAL);
	EXPECT_EQ(fake.control(V4L2_CID_EXPOSURE_ABSOLUTE), exposure);
}

TEST(V4l2FrameSource, UriParametersAreValidated)
{
	auto uri = parseSourceUri(
	        "v4l2:/dev/"
	        "video0?width=1280&height=720&fps=60&format=yuyv&buffers=6&lock_exposure=2");
	ASSERT_TRUE(uri);
	Result<V4l2Options> o = v4l2OptionsFromUri(*uri);
	ASSERT_TRUE(o) << o.error().message();
	EXPECT_EQ(o->width, 1280);
	EXPECT_EQ(o->height, 720);
	EXPECT_DOUBLE_EQ(o->fps, 60);
	EXPECT_EQ(o->pixelFormat, "YUYV");
	EXPECT_EQ(o->buffers, 6);
	EXPECT_DOUBLE_EQ(o->lockExposureSeconds, 2);

	for (const char *bad : { "v4l2:/dev/video0?widht=640", "v4l2:/dev/video0?format=RGB3",
	                         "v4l2:/dev/video0?buffers=2", "v4l2:/dev/video0?fps=0" }) {
		uri = parseSourceUri(bad);
		ASSERT_TRUE(uri);
		o = v4l2OptionsFromUri(*uri);
		ASSERT_FALSE(o) << bad;
		EXPECT_EQ(o.error().code(), ErrorCode::InvalidArgument) << bad;
	}
}

TEST(V4l2FrameSource, TheFactoryOpensTheKernelsDevice)
{
	// No such node here (nor, most likely, anywhere): a clear NotFound naming it.
	ASSERT_FALSE(std::filesystem::exists("/dev/video97"));
	auto s = openFrameSource("v4l2:/dev/video97?width=640&height=480&fps=30&format=MJPG");
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::NotFound);
	EXPECT_NE(s.error().message().find("/dev/video97"), std::string::npos);
}

TEST(V4l2FrameSource, ListsDevicesWithTheirFormatsSizesAndRates)
{
	FakeV4l2Device fake;
	V4l2DeviceList list = listV4l2Devices(fake, { "/dev/video0" });
	ASSERT_EQ(list.devices.size(), 1u) << list.reason;
	const V4l2DeviceInfo &d = list.devices[0];
	EXPECT_EQ(d.card, "Fake camera");
	ASSERT_EQ(d.formats.size(), 3u);
	EXPECT_EQ(d.formats[0].fourcc, "MJPG");
	EXPECT_EQ(d.formats[1].fourcc, "YUYV");
	EXPECT_EQ(d.formats[2].fourcc, "NV12");
	ASSERT_EQ(d.formats[0].sizes.size(), 3u);
	EXPECT_EQ(d.formats[0].sizes[1].width, 640);
	EXPECT_EQ(d.formats[0].sizes[1].fps, (std::vector<double>{ 15, 30, 60 }));
	EXPECT_EQ(fake.openHandles(), 0);

	fake.vanish();
	list = listV4l2Devices(fake, { "/dev/video0" });
	EXPECT_TRUE(list.devices.empty());
	EXPECT_NE(list.reason.find("/dev/video0"), std::string::npos);
}

TEST(V4l2FrameSource, ListingWithoutDevicesSaysWhy)
{
	bool any = false;
	for (const auto &e : std::filesystem::directory_iterator("/dev"))
		any |= e.path().filename().string().rfind("video", 0) == 0;
	if (any)
		GTEST_SKIP() << "this machine has /dev/video* nodes";
	V4l2DeviceList list = listV4l2Devices();
	EXPECT_TRUE(list.devices.empty());
	EXPECT_FALSE(list.reason.empty());
}

} // namespace
} // namespace th
