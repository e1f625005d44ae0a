// The hot path allocates nothing per frame: a counting global operator new
// (this executable only) around one steady-state frame through every live
// component, after a first frame has let them size their buffers.

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "counting_allocator.h"
#include "fake_v4l2_device.h"
#include "live/blendshapes.h"
#include "live/face_easing.h"
#include "live/json_lines_sink.h"
#include "live/live_stats.h"
#include "live/one_euro_filter.h"
#include "live/v4l2_output.h"
#include "live/vmc_sender.h"
#include "platform/bounded_queue.h"
#include "synthetic_face.h"
#include "tracking/face_tracker.h"

namespace th {
namespace {

// A frame as the capture stage hands it on: its buffer travels with it.
struct Frame {
	int64_t sequence = 0;
	std::vector<unsigned char> bytes;
};

TEST(Allocation, NonePerFrameInSteadyState)
{
	BoundedQueue<Frame> queue(4, QueuePolicy::NewestWins);
	OneEuroFilter filter(8, { .minCutoff = 1.0, .beta = 0.1, .dCutoff = 1.0 });
	BlendshapeEstimator::Measures neutral{}, scale{};
	neutral.fill(0.2);
	scale.fill(0.05);
	const BlendshapeEstimator estimator(neutral, scale);
	// A receiver that never reads: 100 bundles fit in its socket buffer.
	const int receiver = ::socket(AF_INET, SOCK_DGRAM, 0);
	ASSERT_GE(receiver, 0);
	sockaddr_in a{};
	a.sin_family = AF_INET;
	a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	socklen_t len = sizeof(a);
	ASSERT_EQ(::bind(receiver, reinterpret_cast<sockaddr *>(&a), sizeof(a)), 0);
	ASSERT_EQ(::getsockname(receiver, reinterpret_cast<sockaddr *>(&a), &len), 0);
	auto vmc = VmcSender::open("127.0.0.1:" + std::to_string(ntohs(a.sin_port)));
	ASSERT_TRUE(vmc.ok()) << vmc.error().message();
	auto json = JsonLinesSink::open("-");
	ASSERT_TRUE(json.ok());
	LiveStats stats;
	std::string status, record;
	status.reserve(256);
	record.reserve(1024);

	std::vector<double> landmarks(136);
	for (size_t i = 0; i < landmarks.size(); ++i)
		landmarks[i] = static_cast<double>((i * 7919) % 200);
	std::vector<double> params(8, 0.5);
	const std::vector<double> neutralParams(8, 0.0);
	FaceEasing easing(neutralParams);
	Frame producer{ 0, std::vector<unsigned char>(65536) };
	Frame consumer{ 0, std::vector<unsigned char>(65536) };

	auto oneFrame = [&](int64_t seq) {
		producer.sequence = seq;
		ASSERT_EQ(queue.push(std::move(producer)), QueueStatus::Ok);
		ASSERT_EQ(queue.tryPop(consumer), QueueStatus::Ok);
		// The consumer's old buffer comes back to the producer for the next frame.
		std::swap(producer, consumer);
		stats.frameIn();
		filter.filter(params, static_cast<double>(seq) / 30.0);
		easing.update(params, seq % 20 < 10, static_cast<double>(seq) / 30.0);
		BlendshapeWeights w;
		ASSERT_TRUE(estimator.estimate(landmarks, w).ok());
		VmcFrame v;
		v.seconds = static_cast<double>(seq) / 30.0;
		v.blendshapes = w;
		(*vmc)->send(v);
		JsonFrame j;
		j.sequence = seq;
		j.bs = params;
		j.landmarks = landmarks;
		j.blendshapes = w;
		(*json)->format(j);
		stats.frameOut(20'000'000 + seq, 0.9);
		stats.setDropped(queue.dropped());
		stats.statusLine(status);
		stats.jsonRecord(seq, record);
	};
	oneFrame(0);
	test::startCountingAllocations(test::AllocationScope::ThisThread);
	for (int64_t seq = 1; seq <= 100; ++seq)
		oneFrame(seq);
	test::stopCountingAllocations();
	EXPECT_EQ(test::countedAllocations(), 0);
	EXPECT_EQ((*vmc)->sent(), 101u);
	::close(receiver);
}

// The virtual webcam converts into the buffer it sized at open; the fake
// device reuses its record of each frame once it has seen as many as it keeps.
TEST(Allocation, NonePerFrameInTheVirtualWebcam)
{
	test::FakeV4l2Device fake;
	fake.setOutputMode();
	auto out = V4l2Output::open(fake, "/dev/video10", 640, 480, 30);
	ASSERT_TRUE(out.ok()) << out.error().message();
	const cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(40, 120, 200));
	for (int i = 0; i < test::FakeV4l2Device::kKeptFrames; ++i)
		ASSERT_TRUE((*out)->write(frame).ok());
	test::startCountingAllocations(test::AllocationScope::ThisThread);
	bool ok = true;
	for (int i = 0; i < 30; ++i)
		ok = (*out)->write(frame).ok() && ok;
	test::stopCountingAllocations();
	EXPECT_TRUE(ok);
	EXPECT_EQ(test::countedAllocations(), 0);
	EXPECT_EQ((*out)->written(), 34u);
}

TEST(Allocation, TrackingAndEncodingAFrameMallocNothing)
{
	// The live tracking stage's work on a frame: the fit, then the face
	// encoded; and the render stage's before OpenGL: the face texture made
	// from b_a. Eigen's temporaries go to malloc, not operator new: counted
	// here with malloc itself.
	if (!test::countsMallocs())
		GTEST_SKIP() << "malloc belongs to the sanitizer in this build: not counted";
	const FaceModel &model = test::syntheticModel();
	FaceTracker tracker(model, nullptr);
	std::vector<cv::Mat> frames;
	for (int k = 0; k < 4; ++k) {
		test::FaceParams p;
		p.mouthOpen = 0.2 + 0.2 * k;
		p.cx = 78 + k;
		frames.push_back(test::renderFace(p));
	}
	FaceEncoding e;
	std::vector<float> scratch, textureScratch;
	cv::Mat texture;
	auto frame = [&](const cv::Mat &image) {
		const TrackResult &r = tracker.track(image);
		model.encode(image, r.shape, e, scratch);
		model.shapeNormalisedImage(e.ba, texture, textureScratch);
	};
	for (const cv::Mat &f : frames)
		frame(f);
	test::startCountingAllocations(test::AllocationScope::ThisThread);
	for (int round = 0; round < 2; ++round)
		for (const cv::Mat &f : frames)
			frame(f);
	test::stopCountingAllocations();
	EXPECT_EQ(test::countedMallocs(), 0);
	EXPECT_EQ(test::countedAllocations(), 0);
}

} // namespace
} // namespace th
