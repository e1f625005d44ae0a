#include "tracking/async_face_detector.h"

#include <algorithm>
#include <chrono>

#include "platform/clock.h"

namespace th {

AsyncFaceDetector::AsyncFaceDetector(Factory make, const AsyncDetectorOptions &options)
        : make_(std::move(make)), options_(options)
{
	boxes_.reserve(options_.maxBoxes);
	thread_ = std::thread([this] { run(); });
}

AsyncFaceDetector::~AsyncFaceDetector()
{
	{
		std::lock_guard lock(mutex_);
		stop_ = true;
	}
	wake_.notify_all();
	thread_.join();
}

std::vector<FaceBox> AsyncFaceDetector::detect(const cv::Mat &image)
{
	std::vector<FaceBox> out;
	{
		std::lock_guard lock(mutex_);
		if (!busy_ && ready_ && !image.empty()) {
			image.copyTo(pending_);
			busy_ = true;
			++submitted_;
			wake_.notify_one();
		}
		const double age = static_cast<double>(monotonicNs() - boxesNs_) * 1e-9;
		if (finished_ > 0 && age <= options_.maxAgeSeconds)
			out = boxes_;
	}
	return out;
}

void AsyncFaceDetector::waitIdle()
{
	std::unique_lock lock(mutex_);
	idle_.wait(lock, [this] { return !busy_; });
}

bool AsyncFaceDetector::ready() const
{
	std::lock_guard lock(mutex_);
	return ready_;
}

uint64_t AsyncFaceDetector::submitted() const
{
	std::lock_guard lock(mutex_);
	return submitted_;
}

uint64_t AsyncFaceDetector::finished() const
{
	std::lock_guard lock(mutex_);
	return finished_;
}

void AsyncFaceDetector::run()
{
	std::unique_ptr<FaceDetector> made = make_ ? make_() : nullptr;
	std::vector<FaceBox> found;
	std::unique_lock lock(mutex_);
	detector_ = std::move(made);
	ready_ = detector_ != nullptr;
	busy_ = false;
	idle_.notify_all();
	for (;;) {
		wake_.wait(lock, [this] { return stop_ || busy_; });
		if (stop_)
			break;
		// pending_ is only written while busy_ is false, so it can be read
		// without the lock.
		lock.unlock();
		found = detector_->detect(pending_);
		lock.lock();
		boxes_.assign(found.begin(),
		              found.begin() + static_cast<std::ptrdiff_t>(
		                                      std::min(found.size(), options_.maxBoxes)));
		boxesNs_ = monotonicNs();
		++finished_;
		busy_ = false;
		idle_.notify_all();
	}
	busy_ = false;
	idle_.notify_all();
}

} // namespace th
