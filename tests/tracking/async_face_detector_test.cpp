// The side-thread detector: detect() never waits for a detection, gives out
// the newest finished one while it is recent, builds its detector once on its
// own thread, and finds nothing without one.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

#include "tracking/async_face_detector.h"

namespace th {
namespace {

// A detector that blocks until the test lets it finish, and counts its calls.
class HeldDetector : public FaceDetector
{
public:
	std::vector<FaceBox> detect(const cv::Mat &image) override
	{
		std::unique_lock lock(mutex);
		++calls;
		lastWidth = image.cols;
		cv.notify_all(); // for widthSeenOnCall()
		cv.wait(lock, [&] { return released > 0; });
		--released;
		return { FaceBox{ 10, 20, 30, 40, 1.0 } };
	}
	// The width of the frame of the n-th call, once the side thread has made
	// it: read under the lock the side thread writes it under.
	int widthSeenOnCall(int n)
	{
		std::unique_lock lock(mutex);
		cv.wait(lock, [&] { return calls >= n; });
		return lastWidth;
	}
	void release()
	{
		{
			std::lock_guard lock(mutex);
			++released;
		}
		cv.notify_all();
	}
	std::mutex mutex;
	std::condition_variable cv;
	int released = 0;
	int calls = 0;
	int lastWidth = 0;
};

TEST(AsyncFaceDetector, NeverWaitsAndGivesTheNewestFinishedDetection)
{
	HeldDetector *held = nullptr;
	std::atomic<int> made{ 0 };
	AsyncFaceDetector d([&] {
		++made;
		auto h = std::make_unique<HeldDetector>();
		held = h.get();
		return h;
	});
	const cv::Mat frame(48, 64, CV_8UC3, cv::Scalar::all(0));
	// Built on its own thread; until then nothing is found or submitted.
	d.waitIdle();
	ASSERT_TRUE(d.ready());
	EXPECT_EQ(made.load(), 1);
	// The detection blocks in the side thread; detect() returns at once, empty.
	EXPECT_TRUE(d.detect(frame).empty());
	EXPECT_TRUE(d.detect(frame).empty()); // busy: not submitted again
	EXPECT_EQ(d.submitted(), 1u);
	held->release();
	d.waitIdle();
	EXPECT_EQ(d.finished(), 1u);
	// The finished boxes are given out (and the next frame submitted).
	const std::vector<FaceBox> boxes = d.detect(frame);
	ASSERT_EQ(boxes.size(), 1u);
	EXPECT_DOUBLE_EQ(boxes[0].width, 30);
	EXPECT_EQ(d.submitted(), 2u);
	EXPECT_EQ(held->widthSeenOnCall(2), 64); // the side thread saw the frame
	held->release();
	d.waitIdle();
}

TEST(AsyncFaceDetector, OldBoxesAreNotGivenOut)
{
	HeldDetector *held = nullptr;
	AsyncFaceDetector d(
	        [&] {
		        auto h = std::make_unique<HeldDetector>();
		        held = h.get();
		        return h;
	        },
	        AsyncDetectorOptions{ .maxAgeSeconds = 0.0 });
	const cv::Mat frame(8, 8, CV_8UC3, cv::Scalar::all(0));
	d.waitIdle();
	(void)d.detect(frame);
	held->release();
	d.waitIdle();
	std::this_thread::sleep_for(std::chrono::milliseconds(2));
	EXPECT_TRUE(d.detect(frame).empty());
	held->release();
	d.waitIdle();
}

TEST(AsyncFaceDetector, WithoutADetectorFindsNothing)
{
	AsyncFaceDetector d([] { return std::unique_ptr<FaceDetector>(); });
	d.waitIdle();
	EXPECT_FALSE(d.ready());
	EXPECT_TRUE(d.detect(cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(0))).empty());
	EXPECT_EQ(d.submitted(), 0u);
}

} // namespace
} // namespace th
