#pragma once

// A scripted frame source for the live pipeline's tests: the tracking tests'
// procedural face, handed out in lock step with a pacing sink (a frame only
// once the one before was consumed, so no queue ever fills and every count is
// exact), and on request losing the device, failing to reopen, or showing no
// face.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "capture/frame_source.h"
#include "synthetic_face.h"

namespace th::test {

// Lock step between the source and the pacing sink.
class Gate
{
public:
	// Blocks until frame `index` may be read; false when interrupted.
	bool waitFor(int64_t index)
	{
		std::unique_lock lock(mutex_);
		cv_.wait(lock, [&] { return interrupted_ || consumed_ >= index; });
		if (interrupted_) {
			interrupted_ = false;
			return false;
		}
		return true;
	}
	void consumed(int64_t index)
	{
		{
			std::lock_guard lock(mutex_);
			consumed_ = std::max(consumed_, index + 1);
		}
		cv_.notify_all();
	}
	void interrupt()
	{
		{
			std::lock_guard lock(mutex_);
			interrupted_ = true;
		}
		cv_.notify_all();
	}
	int64_t count()
	{
		std::lock_guard lock(mutex_);
		return consumed_;
	}

private:
	std::mutex mutex_;
	std::condition_variable cv_;
	int64_t consumed_ = 0;
	bool interrupted_ = false;
};

// Frame k of the scripted take (repeating after 64 frames).
inline FaceParams frameParams(int64_t k)
{
	FaceParams p;
	p.mouthOpen = 0.5 + 0.4 * std::sin(0.3 * static_cast<double>(k));
	p.cx = 80 + 0.3 * static_cast<double>(k % 10);
	return p;
}

struct SourceScript {
	int64_t frames = 20;    // -1: never ends
	int64_t lostAt = -1;    // the device vanishes before this frame
	int reopenFailures = 0; // reopen() attempts that time out first
	bool canReopen = true;  // false: Unsupported
	int64_t blankFrom = -1; // frames from here on show no face
};

class ScriptedSource : public FrameSource
{
public:
	// The frames are drawn here, once (64 of them, repeated after that), so
	// that read() allocates nothing.
	ScriptedSource(Gate &gate, const SourceScript &script) : gate_(gate), script_(script)
	{
		format_ = { kImageSize, kImageSize, 25, "BGR3" };
		for (int64_t k = 0; k < kDrawn; ++k)
			images_.push_back(renderFace(frameParams(k)));
		blank_ = cv::Mat(kImageSize, kImageSize, CV_8UC3, cv::Scalar(128, 128, 128));
	}
	const FrameFormat &format() const override { return format_; }
	const std::string &uri() const override { return uri_; }
	Result<bool> read(Frame &frame) override
	{
		if (next_ == script_.lostAt && !lost_) {
			lost_ = true;
			return Error{ ErrorCode::DeviceLost, uri_ + ": the device vanished" };
		}
		if (script_.frames >= 0 && next_ >= script_.frames)
			return false;
		if (!gate_.waitFor(next_))
			return Error{ ErrorCode::Timeout, uri_ + ": interrupted" };
		if (script_.blankFrom >= 0 && next_ >= script_.blankFrom)
			blank_.copyTo(frame.image);
		else
			images_[static_cast<size_t>(next_ % kDrawn)].copyTo(frame.image);
		frame.index = next_;
		frame.timestampNs = next_ * 40'000'000;
		frame.clock = FrameClock::Media;
		++next_;
		return true;
	}
	void interrupt() override { gate_.interrupt(); }
	Status reopen(int) override
	{
		++reopens;
		if (!script_.canReopen)
			return FrameSource::reopen(0);
		if (reopens <= script_.reopenFailures)
			return Error{ ErrorCode::Timeout, uri_ + ": not back yet" };
		return {};
	}

	std::atomic<int> reopens{ 0 };

private:
	static constexpr int64_t kDrawn = 64;

	Gate &gate_;
	std::vector<cv::Mat> images_;
	cv::Mat blank_;
	SourceScript script_;
	FrameFormat format_;
	std::string uri_ = "test:scripted";
	int64_t next_ = 0;
	bool lost_ = false;
};

} // namespace th::test
