#include "capture/capture_tee.h"

#include <algorithm>
#include <chrono>

#include "platform/clock.h"
#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(CaptureTee)

CaptureMonitor::~CaptureMonitor() = default;

// One frame on its way to the consumer: the bytes as delivered (a grabbing
// source) or the decoded image (a source that reads).
struct CaptureTee::VideoSlot : FrameBuffer {
	std::span<const uint8_t> bytes() const override { return data; }

	std::vector<uint8_t> data;
	CapturedFrame grabbed; // its metadata, without a buffer
	Frame read;            // image and metadata
};

namespace {

// Hands a slot back to the tee when the consumer's last reference goes.
struct SlotRelease {
	std::shared_ptr<CaptureTee> tee;
	void (*release)(CaptureTee &, CaptureTee::VideoSlot *);
	void operator()(const FrameBuffer *buffer) const
	{
		release(*tee, const_cast<CaptureTee::VideoSlot *>(
		                      static_cast<const CaptureTee::VideoSlot *>(buffer)));
	}
};

std::chrono::steady_clock::time_point steadyFromMonotonic(int64_t ns)
{
	// steady_clock is CLOCK_MONOTONIC on Linux; the offset guards the rest.
	const int64_t now = monotonicNs();
	return std::chrono::steady_clock::now() + std::chrono::nanoseconds(ns - now);
}

} // namespace

class CaptureTee::TeeFrameSource : public FrameSource
{
public:
	explicit TeeFrameSource(std::shared_ptr<CaptureTee> tee) : tee_(std::move(tee)) {}
	~TeeFrameSource() override { tee_->close(); }

	const FrameFormat &format() const override { return tee_->videoFormat_; }
	const std::string &uri() const override { return tee_->videoUri_; }
	bool grabs() const override { return tee_->grabs_; }

	Result<bool> read(Frame &frame) override
	{
		CaptureTee &t = *tee_;
		if (t.grabs_)
			return Error{ ErrorCode::Unsupported,
				      t.videoUri_ +
				              ": the recorder grabs; take its frames with grab()" };
		std::unique_lock lock(t.mutex_);
		Result<VideoSlot *> slot = next(lock, std::nullopt);
		if (!slot)
			return slot.error();
		if (!*slot)
			return false;
		VideoSlot *s = *slot;
		s->read.image.copyTo(frame.image);
		frame.encoded.clear();
		frame.timestampNs = s->read.timestampNs;
		frame.index = s->read.index;
		frame.clock = s->read.clock;
		frame.sequence = s->read.sequence;
		lock.unlock();
		t.release(s);
		return true;
	}

	Result<CapturedFrame> grab(int timeoutMs) override
	{
		CaptureTee &t = *tee_;
		if (!t.grabs_)
			return FrameSource::grab(timeoutMs);
		std::unique_lock lock(t.mutex_);
		Result<VideoSlot *> slot = next(lock, timeoutMs < 0 ? 2000 : timeoutMs);
		if (!slot)
			return slot.error();
		if (!*slot) {
			// A camera has no end of its own: the recorder stopped. The
			// consumer is stopped by its owner; until then nothing comes, at
			// the pace of a silent camera.
			t.videoReady_.wait_for(
			        lock, std::chrono::milliseconds(timeoutMs < 0 ? 2000 : timeoutMs),
			        [&t] { return t.videoInterrupted_; });
			t.videoInterrupted_ = false;
			return Error{ ErrorCode::Timeout, t.videoUri_ + ": the recorder stopped" };
		}
		VideoSlot *s = *slot;
		CapturedFrame out = s->grabbed;
		out.buffer = std::shared_ptr<const FrameBuffer>(
		        s,
		        SlotRelease{ tee_, [](CaptureTee &tee, VideoSlot *v) { tee.release(v); } });
		return out;
	}

	void interrupt() override
	{
		{
			std::lock_guard lock(tee_->mutex_);
			tee_->videoInterrupted_ = true;
		}
		tee_->videoReady_.notify_all();
	}

	Status reopen(int timeoutMs) override
	{
		CaptureTee &t = *tee_;
		std::unique_lock lock(t.mutex_);
		const bool back = t.videoReady_.wait_for(
		        lock, std::chrono::milliseconds(std::max(0, timeoutMs)),
		        [&t] { return !t.lost_ || t.videoEnded_ || t.videoInterrupted_; });
		if (t.videoEnded_ && t.lost_)
			return Error{ ErrorCode::Unsupported,
				      t.videoUri_ + ": the recorder gave the camera up" };
		if (!back || t.lost_) {
			t.videoInterrupted_ = false;
			return Error{ ErrorCode::Timeout, t.videoUri_ + ": not back yet" };
		}
		t.lostSeen_ = false;
		return {};
	}

private:
	// The oldest pending frame (marked held), null at the end of the stream,
	// or the loss, the fault, a timeout or an interrupt as an error.
	Result<VideoSlot *> next(std::unique_lock<std::mutex> &lock, std::optional<int> timeoutMs)
	{
		CaptureTee &t = *tee_;
		auto ready = [&t] {
			return !t.pending_.empty() || (t.lost_ && !t.lostSeen_) || t.videoEnded_ ||
			       t.videoInterrupted_;
		};
		if (timeoutMs) {
			if (!t.videoReady_.wait_for(lock, std::chrono::milliseconds(*timeoutMs),
			                            ready))
				return Error{ ErrorCode::Timeout, t.videoUri_ + ": no frame" };
		} else {
			t.videoReady_.wait(lock, ready);
		}
		if (!t.pending_.empty()) {
			VideoSlot *s = t.pending_.front();
			t.pending_.pop_front();
			// Taking a pending frame makes room: a lossless recorder waiting
			// for pending_ to shrink must hear it, for a consumer that holds
			// the frames it takes releases nothing that would wake it.
			t.videoRoom_.notify_all();
			return s;
		}
		if (t.lost_ && !t.lostSeen_) {
			t.lostSeen_ = true;
			return Error{ ErrorCode::DeviceLost,
				      t.videoUri_ + ": the camera was lost" };
		}
		if (t.videoEnded_) {
			if (t.videoFault_)
				return *t.videoFault_;
			return nullptr;
		}
		t.videoInterrupted_ = false;
		return Error{ ErrorCode::Timeout, t.videoUri_ + ": interrupted" };
	}

	std::shared_ptr<CaptureTee> tee_;
};

class CaptureTee::TeeAudioSource : public AudioSource
{
public:
	explicit TeeAudioSource(std::shared_ptr<CaptureTee> tee) : tee_(std::move(tee)) {}
	~TeeAudioSource() override { tee_->close(); }

	const AudioFormat &format() const override { return tee_->audioFormat_; }
	const std::string &uri() const override { return tee_->audioUri_; }

	Result<bool> read(AudioBlock &block, size_t maxFrames) override
	{
		return readUntil(block, maxFrames, -1);
	}

	Result<bool> readUntil(AudioBlock &block, size_t maxFrames, int64_t deadlineNs) override
	{
		CaptureTee &t = *tee_;
		std::unique_lock lock(t.mutex_);
		auto ready = [&t] {
			return !t.audioPending_.empty() || t.audioEnded_ || t.audioInterrupted_;
		};
		if (deadlineNs >= 0) {
			if (!t.audioReady_.wait_until(lock, steadyFromMonotonic(deadlineNs), ready))
				return Error{ ErrorCode::Timeout, t.audioUri_ + ": no audio" };
		} else {
			t.audioReady_.wait(lock, ready);
		}
		if (t.audioPending_.empty()) {
			if (t.audioEnded_) {
				if (t.audioFault_)
					return *t.audioFault_;
				return false;
			}
			t.audioInterrupted_ = false;
			return Error{ ErrorCode::Timeout, t.audioUri_ + ": interrupted" };
		}
		const size_t index = t.audioPending_.front();
		AudioBlock &src = t.audioPool_[index];
		const size_t channels = static_cast<size_t>(std::max(1, t.audioFormat_.channels));
		const size_t frames = src.frames(static_cast<int>(channels));
		const size_t take =
		        std::min(std::max<size_t>(1, maxFrames), frames - t.audioOffset_);
		block.samples.assign(
		        src.samples.begin() +
		                static_cast<std::ptrdiff_t>(t.audioOffset_ * channels),
		        src.samples.begin() +
		                static_cast<std::ptrdiff_t>((t.audioOffset_ + take) * channels));
		const int64_t offset = static_cast<int64_t>(t.audioOffset_);
		block.firstFrame = src.firstFrame + offset;
		block.lostFrames = offset == 0 ? src.lostFrames : 0;
		block.timestampNs = src.timestampNs +
		                    (t.audioFormat_.sampleRate > 0
		                             ? offset * 1'000'000'000 / t.audioFormat_.sampleRate
		                             : 0);
		block.clock = src.clock;
		t.audioOffset_ += take;
		if (t.audioOffset_ >= frames) {
			t.audioOffset_ = 0;
			t.audioPending_.pop_front();
			t.audioFree_.push_back(index);
			lock.unlock();
			t.audioRoom_.notify_all();
		}
		return true;
	}

	void interrupt() override
	{
		{
			std::lock_guard lock(tee_->mutex_);
			tee_->audioInterrupted_ = true;
		}
		tee_->audioReady_.notify_all();
	}

private:
	std::shared_ptr<CaptureTee> tee_;
};

CaptureTee::CaptureTee(const FrameFormat &video, std::string videoUri, bool grabs,
                       const AudioFormat &audio, std::string audioUri, const TeeOptions &options)
        : videoFormat_(video), videoUri_(std::move(videoUri)), grabs_(grabs), audioFormat_(audio),
          audioUri_(std::move(audioUri)), options_(options)
{
	// The pending frames, and as many again that the consumer may hold
	// (being decoded, tracked) before it takes the next.
	const size_t n = std::max<size_t>(1, options_.frames) + 4;
	for (size_t i = 0; i < n; ++i) {
		slots_.push_back(std::make_unique<VideoSlot>());
		free_.push_back(slots_.back().get());
	}
	if (audioFormat_.sampleRate > 0) {
		audioPool_.resize(std::max<size_t>(1, options_.audioBlocks));
		for (size_t i = 0; i < audioPool_.size(); ++i)
			audioFree_.push_back(i);
	}
}

CaptureTee::~CaptureTee() = default;

std::unique_ptr<FrameSource> CaptureTee::frameSource(const std::shared_ptr<CaptureTee> &tee)
{
	return std::make_unique<TeeFrameSource>(tee);
}

std::unique_ptr<AudioSource> CaptureTee::audioSource(const std::shared_ptr<CaptureTee> &tee)
{
	if (tee->audioFormat_.sampleRate <= 0)
		return nullptr;
	return std::make_unique<TeeAudioSource>(tee);
}

uint64_t CaptureTee::droppedFrames() const
{
	std::lock_guard lock(mutex_);
	return droppedFrames_;
}

int64_t CaptureTee::lostAudioFrames() const
{
	std::lock_guard lock(mutex_);
	return audioLostTotal_;
}

void CaptureTee::close()
{
	{
		std::lock_guard lock(mutex_);
		closed_ = true;
	}
	videoRoom_.notify_all();
	audioRoom_.notify_all();
}

CaptureTee::VideoSlot *CaptureTee::slotForFrame(std::unique_lock<std::mutex> &lock)
{
	if (options_.lossless)
		videoRoom_.wait(lock, [this] {
			return closed_ || (!free_.empty() && pending_.size() < options_.frames);
		});
	if (closed_)
		return nullptr;
	if (!free_.empty() && pending_.size() < std::max<size_t>(1, options_.frames)) {
		VideoSlot *s = free_.back();
		free_.pop_back();
		return s;
	}
	if (!pending_.empty()) {
		// The consumer has not taken the oldest: the newest wins.
		VideoSlot *s = pending_.front();
		pending_.pop_front();
		++droppedFrames_;
		return s;
	}
	// The consumer holds every slot: this frame does not reach it.
	++droppedFrames_;
	return nullptr;
}

void CaptureTee::publish(VideoSlot *slot, std::unique_lock<std::mutex> &lock)
{
	pending_.push_back(slot);
	lock.unlock();
	videoReady_.notify_all();
}

void CaptureTee::release(VideoSlot *slot)
{
	{
		std::lock_guard lock(mutex_);
		free_.push_back(slot);
	}
	videoRoom_.notify_all();
}

void CaptureTee::frameGrabbed(const CapturedFrame &frame)
{
	std::unique_lock lock(mutex_);
	VideoSlot *s = slotForFrame(lock);
	if (!s)
		return;
	// The copy is made outside the lock: the slot is the recorder's until
	// published.
	lock.unlock();
	const std::span<const uint8_t> b = frame.bytes();
	s->data.assign(b.begin(), b.end());
	s->grabbed = frame;
	s->grabbed.buffer.reset();
	lock.lock();
	publish(s, lock);
}

void CaptureTee::frameRead(const Frame &frame)
{
	std::unique_lock lock(mutex_);
	VideoSlot *s = slotForFrame(lock);
	if (!s)
		return;
	lock.unlock();
	frame.image.copyTo(s->read.image);
	s->read.timestampNs = frame.timestampNs;
	s->read.index = frame.index;
	s->read.clock = frame.clock;
	s->read.sequence = frame.sequence;
	lock.lock();
	publish(s, lock);
}

void CaptureTee::videoLost()
{
	{
		std::lock_guard lock(mutex_);
		lost_ = true;
		lostSeen_ = false;
	}
	videoReady_.notify_all();
}

void CaptureTee::videoReopened()
{
	{
		std::lock_guard lock(mutex_);
		lost_ = false;
	}
	videoReady_.notify_all();
}

void CaptureTee::videoEnded(const Error *fault)
{
	{
		std::lock_guard lock(mutex_);
		videoEnded_ = true;
		if (fault)
			videoFault_ = *fault;
	}
	videoReady_.notify_all();
}

void CaptureTee::audioRead(const AudioBlock &block)
{
	std::unique_lock lock(mutex_);
	if (options_.lossless)
		audioRoom_.wait(lock, [this] { return closed_ || !audioFree_.empty(); });
	if (closed_ || audioPool_.empty())
		return;
	const int64_t frames =
	        static_cast<int64_t>(block.frames(std::max(1, audioFormat_.channels)));
	if (audioFree_.empty()) {
		// The consumer fell two seconds behind: this block is lost to it, as
		// in a sound card's overrun, and the next one it gets says so.
		audioLost_ += frames;
		audioLostTotal_ += frames;
		TH_LOG(CaptureTee, Debug)
		        << audioUri_ << ": the live consumer lost " << frames << " sample frames";
		return;
	}
	const size_t index = audioFree_.back();
	audioFree_.pop_back();
	AudioBlock &dst = audioPool_[index];
	dst.samples.assign(block.samples.begin(), block.samples.end());
	dst.timestampNs = block.timestampNs;
	dst.firstFrame = block.firstFrame;
	dst.lostFrames = block.lostFrames + audioLost_;
	dst.clock = block.clock;
	audioLost_ = 0;
	audioPending_.push_back(index);
	lock.unlock();
	audioReady_.notify_all();
}

void CaptureTee::audioEnded(const Error *fault)
{
	{
		std::lock_guard lock(mutex_);
		audioEnded_ = true;
		if (fault)
			audioFault_ = *fault;
	}
	audioReady_.notify_all();
}

} // namespace th
