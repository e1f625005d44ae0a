#pragma once

// A face detector that never makes its caller wait: the detection runs on a side
// thread, so that a live tracker that lost the face goes on fitting every frame
// (from the prior) while the detector works through one. detect() hands the
// frame to the side thread when it is idle and returns the boxes of the newest
// detection it has finished, if that is recent enough; the boxes are then a few
// frames old, which a head-mounted camera, where the face barely moves in the
// image, allows.
//
// The detector inside is made once, at start, on the side thread itself:
// dlib's takes seconds to build, and a live process should not wait for it
// before showing its first frame. Until it is ready, detect() finds nothing.

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "tracking/face_detector.h"

namespace th {

struct AsyncDetectorOptions {
	// Boxes from a detection that finished longer ago than this are not given
	// out: the face may have moved.
	double maxAgeSeconds = 1.0;
	// Most boxes kept from one detection (the tracker tries two).
	size_t maxBoxes = 4;
};

class AsyncFaceDetector : public FaceDetector
{
public:
	using Factory = std::function<std::unique_ptr<FaceDetector>()>;

	// `make` runs once, on the side thread; it may return null (no detector:
	// detect() then never finds a face).
	explicit AsyncFaceDetector(Factory make, const AsyncDetectorOptions &options = {});
	// Waits for a detection in progress, then stops the thread.
	~AsyncFaceDetector() override;
	AsyncFaceDetector(const AsyncFaceDetector &) = delete;
	AsyncFaceDetector &operator=(const AsyncFaceDetector &) = delete;

	// Never blocks on a detection: submits `image` (copied into the side
	// thread's buffer) when the thread is idle, and returns the recent boxes.
	std::vector<FaceBox> detect(const cv::Mat &image) override;

	// Blocks until the detector is built and has finished what was submitted.
	void waitIdle();
	// The detector has been built (and was not null).
	bool ready() const;

	uint64_t submitted() const;
	uint64_t finished() const;

private:
	void run();

	Factory make_;
	std::unique_ptr<FaceDetector> detector_; // the side thread's own
	AsyncDetectorOptions options_;
	mutable std::mutex mutex_;
	std::condition_variable wake_;
	std::condition_variable idle_;
	cv::Mat pending_;            // the frame the thread works on (reused)
	std::vector<FaceBox> boxes_; // the newest finished detection
	int64_t boxesNs_ = 0;        // when it finished (CLOCK_MONOTONIC)
	bool busy_ = true;           // building, or a frame is pending or being detected
	bool ready_ = false;
	bool stop_ = false;
	uint64_t submitted_ = 0;
	uint64_t finished_ = 0;
	std::thread thread_; // last: started after every member above exists
};

} // namespace th
