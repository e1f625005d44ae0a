#include "capture/take_recorder.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "capture/frame_decoder.h"
#include "capture/jpeg_header.h"
#include "capture/take_repair.h"
#include "platform/clock.h"
#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(TakeRecorder)

namespace {

constexpr int kGrabTimeoutMs = 500;
constexpr int64_t kAudioRingNs = 1'000'000'000; // audio kept for a take's start, and more
constexpr int64_t kLevelWindowNs = 100'000'000;

} // namespace

const char *recorderStateName(RecorderState state)
{
	switch (state) {
	case RecorderState::Idle:
		return "idle";
	case RecorderState::Armed:
		return "armed";
	case RecorderState::Recording:
		return "recording";
	case RecorderState::Finishing:
		return "finishing";
	}
	return "?";
}

// One captured frame or audio block on its way to the writer. Items are
// recycled, so their buffers keep their capacity from frame to frame.
struct TakeRecorder::Item {
	enum class Kind { Frame, Audio } kind = Kind::Frame;
	int64_t timestampNs = 0;
	std::vector<uint8_t> jpeg; // MJPEG as delivered; empty for a raw frame
	cv::Mat bgr;               // a raw (YUYV, NV12, BGR) frame, decoded
	uint64_t gap = 0;          // frames the device skipped before this one
	uint64_t number = 0;       // the video thread's count of frames, from 1
	AudioBlock audio;
	int64_t consumed = 0;    // audio frames of the block already dealt with
	bool gapWritten = false; // its overrun's silence is written

	size_t bytes() const
	{
		if (kind == Kind::Audio)
			return audio.samples.size() * sizeof(int16_t);
		return jpeg.empty() ? bgr.total() * bgr.elemSize() : jpeg.size();
	}
};

TakeRecorder::TakeRecorder(Corpus &corpus, std::unique_ptr<FrameSource> video,
                           std::unique_ptr<AudioSource> audio, const RecorderOptions &options)
        : corpus_(corpus), video_(std::move(video)), audio_(std::move(audio)), options_(options),
          framePeriodNs_(static_cast<int64_t>(std::llround(1e9 / std::max(1.0, corpus.info().fps))))
{
	if (audio_) {
		audioRate_ = audio_->format().sampleRate;
		audioChannels_ = audio_->format().channels;
	}
}

Result<std::unique_ptr<TakeRecorder>> TakeRecorder::create(Corpus &corpus,
                                                           std::unique_ptr<FrameSource> video,
                                                           std::unique_ptr<AudioSource> audio,
                                                           const RecorderOptions &options)
{
	if (!video)
		return Error{ ErrorCode::InvalidArgument, "record: no video source" };
	const CorpusInfo &ci = corpus.info();
	const FrameFormat &vf = video->format();
	if (vf.width != ci.width || vf.height != ci.height)
		return Error{ ErrorCode::InvalidArgument,
			      video->uri() + ": frames are " + std::to_string(vf.width) + "x" +
			              std::to_string(vf.height) + ", the corpus " +
			              corpus.dir().string() + " is " + std::to_string(ci.width) +
			              "x" + std::to_string(ci.height) };
	if (ci.audioRate > 0 && !audio)
		return Error{ ErrorCode::InvalidArgument,
			      corpus.dir().string() + ": the corpus has audio (" +
			              std::to_string(ci.audioRate) + " Hz); give an audio source" };
	if (audio) {
		const AudioFormat &af = audio->format();
		if (ci.audioRate == 0)
			return Error{ ErrorCode::InvalidArgument,
				      corpus.dir().string() +
				              ": the corpus has no audio; record it without an "
				              "audio source, or into a new corpus" };
		if (af.sampleRate != ci.audioRate || af.channels != ci.audioChannels)
			return Error{ ErrorCode::InvalidArgument,
				      audio->uri() + ": audio is " + std::to_string(af.sampleRate) +
				              " Hz, " + std::to_string(af.channels) +
				              " channel(s); the corpus " + corpus.dir().string() +
				              " is " + std::to_string(ci.audioRate) + " Hz, " +
				              std::to_string(ci.audioChannels) };
	}
	if (options.audioBlockMs < 1 || options.flushIntervalMs < 1 ||
	    options.reopenTimeoutMs < 1 || options.audioWaitMs < 0)
		return Error{ ErrorCode::InvalidArgument, "record: bad recorder options" };
	return std::unique_ptr<TakeRecorder>(
	        new TakeRecorder(corpus, std::move(video), std::move(audio), options));
}

TakeRecorder::~TakeRecorder()
{
	stop();
}

const FrameFormat &TakeRecorder::videoFormat() const
{
	return video_->format();
}

Status TakeRecorder::start()
{
	if (started_)
		return Error{ ErrorCode::InvalidArgument, "record: already started" };
	{
		std::lock_guard lock(mutex_);
		started_ = true;
		audioDone_ = !audio_;
	}
	writerThread_ = std::thread([this] { writerLoop(); });
	videoThread_ = std::thread([this] { videoLoop(); });
	if (audio_)
		audioThread_ = std::thread([this] { audioLoop(); });
	return {};
}

void TakeRecorder::setMonitor(std::shared_ptr<CaptureMonitor> monitor)
{
	monitor_ = std::move(monitor);
}

void TakeRecorder::stop()
{
	if (!started_ || stopped_)
		return;
	stopped_ = true;
	stopping_ = true;
	video_->interrupt();
	if (audio_)
		audio_->interrupt();
	if (videoThread_.joinable())
		videoThread_.join();
	if (audioThread_.joinable())
		audioThread_.join();
	{
		std::lock_guard lock(mutex_);
		writerExit_ = true;
	}
	wake_.notify_all();
	if (writerThread_.joinable())
		writerThread_.join();
}

std::unique_ptr<TakeRecorder::Item> TakeRecorder::spareItem()
{
	std::lock_guard lock(mutex_);
	if (spare_.empty())
		return std::make_unique<Item>();
	std::unique_ptr<Item> item = std::move(spare_.back());
	spare_.pop_back();
	return item;
}

void TakeRecorder::recycle(std::unique_ptr<Item> item)
{
	std::lock_guard lock(mutex_);
	spare_.push_back(std::move(item));
}

void TakeRecorder::push(std::unique_ptr<Item> item)
{
	{
		std::lock_guard lock(mutex_);
		queuedBytes_ += item->bytes();
		if (item->kind == Item::Kind::Frame)
			queuedFrames_++;
		else
			queuedAudio_++;
		queue_.push_back(std::move(item));
	}
	wake_.notify_all();
}

// ---- video thread -------------------------------------------------------

void TakeRecorder::videoLoop()
{
	FrameDecoder decoder;
	Frame frame;
	auto lost = [this] {
		{
			std::lock_guard lock(mutex_);
			stats_.deviceLost++;
			stats_.sourceLost = true;
		}
		TH_LOG(TakeRecorder, Warning) << video_->uri() << ": camera lost; reopening";
		if (monitor_)
			monitor_->videoLost();
		while (!stopping_) {
			Status s = video_->reopen(options_.reopenTimeoutMs);
			if (s)
				break;
			if (s.error().code() == ErrorCode::Unsupported)
				return false;
		}
		if (monitor_ && !stopping_)
			monitor_->videoReopened();
		std::lock_guard lock(mutex_);
		stats_.sourceLost = false;
		lastSequence_ = -1;
		return !stopping_;
	};
	std::optional<Error> failure;
	auto fatal = [this, &failure](const Error &e) {
		failure = e;
		TH_LOG(TakeRecorder, Error) << e.message();
		std::lock_guard lock(mutex_);
		stats_.error = e.message();
	};
	while (!stopping_) {
		std::unique_ptr<Item> item = spareItem();
		item->kind = Item::Kind::Frame;
		int64_t sequence = -1;
		Error fault{ ErrorCode::Internal, "" };
		bool faulted = false;
		bool ended = false;
		if (video_->grabs()) {
			Result<CapturedFrame> got = video_->grab(kGrabTimeoutMs);
			if (!got) {
				fault = got.error();
				faulted = true;
			} else {
				item->timestampNs = got->timestampNs;
				sequence = got->sequence;
				if (got->pixelFormat == "MJPG") {
					const std::span<const uint8_t> b = got->bytes();
					item->jpeg.assign(b.begin(), b.end());
					// A camera may deliver a broken payload without flagging
					// it: checked here (the header only, no decode), it is
					// skipped like a flagged one instead of ending the take.
					Result<JpegSize> size = jpegFrameSize(item->jpeg);
					if (!size || size->width != got->width ||
					    size->height != got->height) {
						fault = Error{
							ErrorCode::Transient,
							video_->uri() +
							        ": a frame is not a whole JPEG"
						};
						faulted = true;
					}
				} else {
					item->jpeg.clear();
					if (Status s = decoder.decode(*got, item->bgr); !s) {
						fault = Error{ ErrorCode::Transient,
							       s.error().message() };
						faulted = true;
					}
				}
				if (monitor_ && !faulted)
					monitor_->frameGrabbed(*got);
			}
		} else {
			Result<bool> got = video_->read(frame);
			if (!got) {
				fault = got.error();
				faulted = true;
			} else if (!*got) {
				ended = true;
			} else {
				item->timestampNs = frame.timestampNs;
				sequence = frame.sequence;
				if (!frame.encoded.empty()) {
					item->jpeg.assign(frame.encoded.begin(),
					                  frame.encoded.end());
				} else {
					item->jpeg.clear();
					frame.image.copyTo(item->bgr);
				}
				if (monitor_)
					monitor_->frameRead(frame);
			}
		}
		if (ended) {
			recycle(std::move(item));
			std::lock_guard lock(mutex_);
			stats_.videoEnded = true;
			break;
		}
		if (faulted) {
			recycle(std::move(item));
			if (fault.code() == ErrorCode::Timeout)
				continue;
			if (fault.code() == ErrorCode::Transient ||
			    fault.code() == ErrorCode::Corrupt) {
				std::lock_guard lock(mutex_);
				stats_.corrupt++;
				continue;
			}
			if (fault.code() == ErrorCode::DeviceLost && lost())
				continue;
			if (!stopping_)
				fatal(fault);
			break;
		}
		{
			std::lock_guard lock(mutex_);
			stats_.frames++;
			item->number = stats_.frames;
			if (sequence >= 0 && lastSequence_ >= 0 && sequence > lastSequence_ + 1) {
				item->gap = static_cast<uint64_t>(sequence - lastSequence_ - 1);
				stats_.dropped += item->gap;
			} else {
				item->gap = 0;
			}
			lastSequence_ = sequence;
			if (frameWanted_.exchange(false)) {
				frameJpeg_ = item->jpeg;
				if (item->jpeg.empty())
					item->bgr.copyTo(frameBgr_);
				frameReady_ = true;
			}
			recentFrameNs_.push_back(item->timestampNs);
			while (recentFrameNs_.size() > 1 &&
			       recentFrameNs_.front() < item->timestampNs - 1'000'000'000)
				recentFrameNs_.pop_front();
			if (recentFrameNs_.size() > 1 &&
			    recentFrameNs_.back() > recentFrameNs_.front())
				stats_.fps = static_cast<double>(recentFrameNs_.size() - 1) * 1e9 /
				             static_cast<double>(recentFrameNs_.back() -
				                                 recentFrameNs_.front());
		}
		push(std::move(item));
	}
	if (monitor_)
		monitor_->videoEnded(failure ? &*failure : nullptr);
	{
		std::lock_guard lock(mutex_);
		videoDone_ = true;
	}
	wake_.notify_all();
}

// ---- audio thread -------------------------------------------------------

void TakeRecorder::audioLoop()
{
	const size_t blockFrames = static_cast<size_t>(
	        std::max<int64_t>(1, int64_t{ audioRate_ } * options_.audioBlockMs / 1000));
	std::optional<Error> failure;
	while (!stopping_) {
		std::unique_ptr<Item> item = spareItem();
		item->kind = Item::Kind::Audio;
		Result<bool> got = audio_->read(item->audio, blockFrames);
		if (!got) {
			recycle(std::move(item));
			const ErrorCode code = got.error().code();
			if (code == ErrorCode::Timeout)
				continue;
			if (code == ErrorCode::Transient) {
				std::lock_guard lock(mutex_);
				stats_.overruns++;
				continue;
			}
			if (!stopping_) {
				failure = got.error();
				TH_LOG(TakeRecorder, Error) << got.error().message();
				std::lock_guard lock(mutex_);
				stats_.error = got.error().message();
			}
			break;
		}
		if (!*got) {
			recycle(std::move(item));
			std::lock_guard lock(mutex_);
			stats_.audioEnded = true;
			break;
		}
		item->timestampNs = item->audio.timestampNs;
		int peak = 0;
		uint64_t clipped = 0;
		for (int16_t s : item->audio.samples) {
			const int a = std::abs(static_cast<int>(s));
			peak = std::max(peak, a);
			clipped += a >= 32767;
		}
		speech_.feed(item->audio.samples, audioChannels_, audioRate_, item->timestampNs);
		{
			std::lock_guard lock(mutex_);
			stats_.speaking = speech_.speaking();
			stats_.speechStartNs = speech_.speechStartNs();
			stats_.silenceStartNs = speech_.silenceStartNs();
			stats_.clipped += clipped;
			if (item->audio.lostFrames > 0) {
				stats_.overruns++;
				stats_.lostAudioFrames += item->audio.lostFrames;
			}
			recentPeaks_.emplace_back(item->timestampNs, peak);
			while (recentPeaks_.size() > 1 &&
			       recentPeaks_.front().first < item->timestampNs - kLevelWindowNs)
				recentPeaks_.pop_front();
			int held = 0;
			for (const auto &p : recentPeaks_)
				held = std::max(held, p.second);
			stats_.levelDb = held > 0 ? 20.0 * std::log10(held / 32768.0) : -120.0;
		}
		if (monitor_)
			monitor_->audioRead(item->audio);
		push(std::move(item));
	}
	if (monitor_)
		monitor_->audioEnded(failure ? &*failure : nullptr);
	{
		std::lock_guard lock(mutex_);
		audioDone_ = true;
	}
	wake_.notify_all();
}

// ---- the take, requested from the caller's thread -----------------------

Status TakeRecorder::beginTake(const TakeInfo &info, int64_t maxFrames, int64_t startAtNs)
{
	{
		std::lock_guard lock(mutex_);
		if (takeOpen_)
			return Error{ ErrorCode::InvalidArgument,
				      "record: take \"" + stats_.takeId + "\" is being recorded" };
		if (videoDone_)
			return Error{ ErrorCode::InvalidArgument,
				      video_->uri() + ": the source has ended; no take can start" };
	}
	auto writer = TakeWriter::begin(corpus_, info);
	if (!writer)
		return writer.error();
	(*writer)->setJpegQuality(options_.jpegQuality);
	{
		std::lock_guard lock(mutex_);
		pendingTake_ = std::move(*writer);
		pendingMaxFrames_ = std::max<int64_t>(0, maxFrames);
		pendingStartAtNs_ = startAtNs;
		pendingFromFrame_ = stats_.frames;
		takeOpen_ = true;
		endRequested_ = false;
		discardRequested_ = false;
		result_.reset();
		stats_.takeId = info.id;
		stats_.takeFrames = 0;
		stats_.takeSeconds = 0;
		stats_.takeDropped = 0;
	}
	wake_.notify_all();
	return {};
}

Result<TakeResult> TakeRecorder::endTake()
{
	std::unique_lock lock(mutex_);
	if (autoResult_) {
		TakeResult r = std::move(*autoResult_);
		autoResult_.reset();
		return r;
	}
	if (!takeOpen_)
		return Error{ ErrorCode::InvalidArgument, "record: no take is being recorded" };
	if (!started_ || writerExit_) {
		// No writer to hand the take to: it never saw a frame.
		TakeResult r;
		r.id = stats_.takeId;
		r.error = "no frame arrived during the take";
		if (pendingTake_)
			pendingTake_->abandon();
		pendingTake_.reset();
		takeOpen_ = false;
		return r;
	}
	endRequested_ = true;
	endAtFrame_ = stats_.frames; // the frames captured until now are the take's
	wake_.notify_all();
	resultReady_.wait(lock, [this] { return result_.has_value() || autoResult_.has_value(); });
	std::optional<TakeResult> &r = result_ ? result_ : autoResult_;
	TakeResult out = std::move(*r);
	r.reset();
	return out;
}

Status TakeRecorder::discardTake()
{
	std::unique_lock lock(mutex_);
	if (autoResult_)
		return Error{ ErrorCode::InvalidArgument,
			      "record: take \"" + autoResult_->id + "\" has already ended" };
	if (!takeOpen_)
		return Error{ ErrorCode::InvalidArgument, "record: no take is being recorded" };
	if (!started_ || writerExit_) {
		if (pendingTake_)
			pendingTake_->abandon();
		pendingTake_.reset();
		takeOpen_ = false;
		return {};
	}
	discardRequested_ = true;
	wake_.notify_all();
	resultReady_.wait(lock, [this] { return result_.has_value() || autoResult_.has_value(); });
	if (result_) {
		result_.reset();
		return {};
	}
	// It ended by itself (its set length, the source's end) before the
	// discard reached it: its result stays for takeEnded().
	return Error{ ErrorCode::InvalidArgument,
		      "record: take \"" + autoResult_->id + "\" had already ended" };
}

std::optional<TakeResult> TakeRecorder::takeEnded()
{
	std::lock_guard lock(mutex_);
	std::optional<TakeResult> r = std::move(autoResult_);
	autoResult_.reset();
	return r;
}

void TakeRecorder::requestFrame()
{
	frameWanted_ = true;
}

bool TakeRecorder::takeFrame(std::vector<uint8_t> &jpeg, cv::Mat &bgr)
{
	std::lock_guard lock(mutex_);
	if (!frameReady_)
		return false;
	frameReady_ = false;
	jpeg.swap(frameJpeg_);
	if (jpeg.empty())
		frameBgr_.copyTo(bgr);
	return true;
}

RecorderStats TakeRecorder::stats() const
{
	std::lock_guard lock(mutex_);
	RecorderStats s = stats_;
	s.queuedBytes = queuedBytes_;
	return s;
}

// ---- writer thread ------------------------------------------------------

void TakeRecorder::writerLoop()
{
	const int64_t framePeriodNs = framePeriodNs_;
	for (;;) {
		std::unique_ptr<Item> item;
		bool exiting = false;
		bool videoOver = false;
		bool audioOver = false;
		bool discard = false;
		bool end = false;
		bool arming = false;
		int64_t armAtNs = -1;
		uint64_t endAt = 0;
		{
			std::unique_lock lock(mutex_);
			wake_.wait_for(lock, std::chrono::milliseconds(50), [this] {
				return !queue_.empty() || writerExit_ || (pendingTake_ && !take_) ||
				       discardRequested_ ||
				       (endRequested_ && state_ != RecorderState::Finishing);
			});
			if (pendingTake_ && !take_) {
				take_ = std::move(pendingTake_);
				maxFrames_ = pendingMaxFrames_;
				armAtNs = pendingStartAtNs_;
				fromFrame_ = pendingFromFrame_;
				arming = true;
				// Nothing of the last take's fault carries over.
				takeFaulted_ = false;
				takeFault_.clear();
				state_ = RecorderState::Armed;
				stats_.state = state_;
			}
			if (!queue_.empty()) {
				item = std::move(queue_.front());
				queue_.pop_front();
				queuedBytes_ -= item->bytes();
				if (item->kind == Item::Kind::Frame)
					queuedFrames_--;
				else
					queuedAudio_--;
			}
			exiting = writerExit_ && queue_.empty() && !item;
			videoOver = videoDone_ && queuedFrames_ == 0 &&
			            !(item && item->kind == Item::Kind::Frame);
			// Over once the audio thread is done and its last block is
			// out of the queue (this one is written before the check).
			audioOver = audioDone_ && queuedAudio_ == 0;
			discard = discardRequested_;
			end = endRequested_;
			endAt = endAtFrame_;
			if (queuedBytes_ > options_.maxQueuedBytes && take_ && !takeFaulted_) {
				takeFaulted_ = true;
				takeFault_ = "the disk cannot keep up (" +
				             std::to_string(queuedBytes_ >> 20) +
				             " MiB waiting to be written)";
			}
		}

		if (arming)
			armTake(armAtNs, framePeriodNs);
		if (take_ && discard) {
			take_->abandon();
			take_.reset();
			TakeResult r;
			r.id = stats().takeId;
			r.error = "discarded";
			deliver(std::move(r), true);
		}
		if (item) {
			if (item->kind == Item::Kind::Frame) {
				lastSeenFrame_ = item->number;
				lastSeenFrameNs_ = item->timestampNs;
			}
			if (item->kind == Item::Kind::Frame && state_ == RecorderState::Idle)
				keepFrame(item);
			else if (item->kind == Item::Kind::Frame)
				onFrame(*item, end ? endAt : 0, framePeriodNs);
			else
				onAudio(item);
			if (item)
				recycle(std::move(item));
		}
		if (take_)
			advanceTake(end, endAt, videoOver, audioOver, exiting, framePeriodNs);
		if (exiting && !take_)
			break;
	}
	std::lock_guard lock(mutex_);
	for (auto &i : audioRing_)
		spare_.push_back(std::move(i));
	audioRing_.clear();
	for (auto &i : heldAudio_)
		spare_.push_back(std::move(i));
	heldAudio_.clear();
	for (auto &i : videoRing_)
		spare_.push_back(std::move(i));
	videoRing_.clear();
}

// What the take does after an item: start finishing when asked to, or when
// the video is over; finish once the audio has reached the end of the last
// frame (or cannot: it ended, or did not come within audioWaitMs); flush.
void TakeRecorder::advanceTake(bool end, uint64_t endAtFrame, bool videoOver, bool audioOver,
                               bool exiting, int64_t framePeriodNs)
{
	if (takeFaulted_ && state_ != RecorderState::Finishing) {
		beginFinishing(lastFrameNs_ + framePeriodNs);
		finishTake(end);
		return;
	}
	if (state_ == RecorderState::Armed) {
		// Ended before its first frame: once the writer has seen every frame
		// captured before the end, none of them started it.
		if (!((end && lastSeenFrame_ >= endAtFrame) || videoOver || exiting))
			return;
		// Ended before a frame came: nothing to keep.
		take_->abandon();
		take_.reset();
		TakeResult r;
		r.id = stats().takeId;
		r.error = videoOver ? "the source ended before the take's first frame"
		                    : "no frame arrived during the take";
		deliver(std::move(r), end);
		return;
	}
	// Asked to end: the frames captured before the request are still the
	// take's, however far behind the writer is.
	if (state_ == RecorderState::Recording &&
	    ((end && lastFrameNumber_ >= endAtFrame) || videoOver || exiting))
		beginFinishing(lastFrameNs_ + framePeriodNs);
	if (state_ == RecorderState::Finishing) {
		const bool timedOut = monotonicNs() - finishingSinceNs_ >
		                      int64_t{ options_.audioWaitMs } * 1'000'000;
		if (!audio_ || audioReached(takeEndNs_) || audioOver || exiting || timedOut) {
			finishTake(end);
			return;
		}
	}
	const int64_t now = monotonicNs();
	if (now - lastFlushNs_ >= int64_t{ options_.flushIntervalMs } * 1'000'000) {
		lastFlushNs_ = now;
		if (Status s = take_->flush(); !s)
			failTake(s.error());
	}
}

void TakeRecorder::beginFinishing(int64_t endNs)
{
	state_ = RecorderState::Finishing;
	takeEndNs_ = endNs;
	finishingSinceNs_ = monotonicNs();
	std::lock_guard lock(mutex_);
	stats_.state = state_;
}

// A take that starts in the past starts with the frames kept for that; the
// rest of what was kept is not the take's.
void TakeRecorder::armTake(int64_t startAtNs, int64_t framePeriodNs)
{
	startAtNs_ = startAtNs;
	std::deque<std::unique_ptr<Item>> kept;
	kept.swap(videoRing_);
	for (auto &frame : kept) {
		if (startAtNs >= 0 && frame->timestampNs >= startAtNs && take_)
			onFrame(*frame, 0, framePeriodNs);
		recycle(std::move(frame));
	}
}

void TakeRecorder::onFrame(Item &item, uint64_t endAtFrame, int64_t framePeriodNs)
{
	if (state_ == RecorderState::Armed) {
		// From the given time, or else from the first frame captured after
		// beginTake.
		if (startAtNs_ >= 0 ? item.timestampNs < startAtNs_ : item.number <= fromFrame_)
			return;
		startTake(item);
	}
	if (state_ != RecorderState::Recording || takeFaulted_)
		return;
	if (endAtFrame > 0 && item.number > endAtFrame) {
		beginFinishing(lastFrameNs_ + framePeriodNs);
		return;
	}
	if (maxFrames_ > 0 && take_->frameCount() >= maxFrames_) {
		beginFinishing(lastFrameNs_ + framePeriodNs);
		return;
	}
	Status s = item.jpeg.empty() ? take_->writeFrame(item.bgr, item.timestampNs)
	                             : take_->writeEncodedFrame(item.jpeg, item.timestampNs);
	if (!s) {
		failTake(s.error());
		return;
	}
	lastFrameNs_ = item.timestampNs;
	lastFrameNumber_ = item.number;
	if (take_->frameCount() > 1)
		takeDropped_ += item.gap;
	releaseAudio(lastFrameNs_ + framePeriodNs);
	std::lock_guard lock(mutex_);
	stats_.takeFrames = take_->frameCount();
	stats_.takeSeconds = static_cast<double>(take_->frameCount()) / corpus_.info().fps;
	stats_.takeDropped = takeDropped_;
}

void TakeRecorder::startTake(const Item &first)
{
	state_ = RecorderState::Recording;
	takeStartNs_ = first.timestampNs;
	lastFrameNs_ = first.timestampNs;
	audioStarted_ = false;
	audioStartNs_ = 0;
	audioWritten_ = 0;
	takeFaulted_ = false;
	takeFault_.clear();
	takeDropped_ = 0;
	lastFlushNs_ = monotonicNs();
	{
		std::lock_guard lock(mutex_);
		stats_.state = state_;
	}
	// The audio captured up to the first frame: from its time on, it is the
	// take's.
	for (auto &block : audioRing_) {
		block->consumed = 0;
		// A gap before the take's first block is not the take's (writeAudio
		// skips it); one after it is, and is written as silence.
		block->gapWritten = false;
		heldAudio_.push_back(std::move(block));
	}
	audioRing_.clear();
}

void TakeRecorder::onAudio(std::unique_ptr<Item> &item)
{
	item->consumed = 0;
	item->gapWritten = false;
	if (state_ == RecorderState::Recording || state_ == RecorderState::Finishing) {
		heldAudio_.push_back(std::move(item));
		releaseAudio(state_ == RecorderState::Finishing ? takeEndNs_
		                                                : lastFrameNs_ + framePeriodNs_);
		return;
	}
	// No take yet: keep the last second for the next take's start.
	keepForNextTake(std::move(item));
}

void TakeRecorder::keepFrame(std::unique_ptr<Item> &item)
{
	videoRing_.push_back(std::move(item));
	const int64_t keepNs = int64_t{ options_.preRollMs } * 1'000'000;
	while (!videoRing_.empty() &&
	       videoRing_.front()->timestampNs < videoRing_.back()->timestampNs - keepNs) {
		recycle(std::move(videoRing_.front()));
		videoRing_.pop_front();
	}
}

void TakeRecorder::keepForNextTake(std::unique_ptr<Item> item)
{
	audioRing_.push_back(std::move(item));
	// As far back as a take may start, and half a second more, from the
	// newest frame: the audio may run ahead of the frames (a replayed source
	// read as fast as it goes, frames another consumer holds up), and the
	// next take starts at one of those frames.
	const int64_t keepNs = kAudioRingNs / 2 + int64_t{ options_.preRollMs } * 1'000'000;
	// Thirty seconds at most, however late the frames (or before the first).
	constexpr int64_t kMaxAheadNs = 30'000'000'000;
	const int64_t newestAudioNs = audioRing_.back()->timestampNs;
	const int64_t fromNs =
	        lastSeenFrame_ > 0 ? std::max(std::min(lastSeenFrameNs_, newestAudioNs) - keepNs,
	                                      newestAudioNs - kMaxAheadNs)
	                           : newestAudioNs - kMaxAheadNs;
	while (audioRing_.size() > 1 && audioRing_.front()->timestampNs < fromNs) {
		recycle(std::move(audioRing_.front()));
		audioRing_.pop_front();
	}
}

// Audio is written no further than the end of the last frame written, so
// that a take's sound never runs past its pictures (audio often arrives
// ahead of the frames: a replayed take delivers it all at once). What waits
// is held, in order.
void TakeRecorder::releaseAudio(int64_t limitNs)
{
	while (!heldAudio_.empty() && !takeFaulted_) {
		Item &block = *heldAudio_.front();
		block.consumed = writeAudio(block, limitNs);
		if (block.consumed < static_cast<int64_t>(block.audio.frames(audioChannels_)))
			return;
		recycle(std::move(heldAudio_.front()));
		heldAudio_.pop_front();
	}
}

// Writes the part of `item` from its frame `consumed` on that belongs to the
// take: from the first frame's time (the first block), up to `limitNs`.
// Returns how far the block is dealt with. After the first block the stream
// is taken as contiguous, with an overrun's lost frames written as silence,
// so that timestamp jitter never moves a sample.
int64_t TakeRecorder::writeAudio(Item &item, int64_t limitNs)
{
	const AudioBlock &block = item.audio;
	const int ch = audioChannels_;
	const int64_t n = static_cast<int64_t>(block.frames(ch));
	int64_t from = item.consumed;
	if (!audioStarted_) {
		const int64_t skip = static_cast<int64_t>(std::llround(
		        static_cast<double>(takeStartNs_ - block.timestampNs) * audioRate_ / 1e9));
		if (skip >= n)
			return n; // wholly before the take
		from = std::max(from, skip);
		audioStarted_ = true;
		item.gapWritten = true;
		audioStartNs_ = block.timestampNs +
		                static_cast<int64_t>(
		                        std::llround(static_cast<double>(from) * 1e9 / audioRate_));
		take_->setAudioStartNs(audioStartNs_);
	}
	if (!item.gapWritten) {
		item.gapWritten = true;
		// In pieces of at most a second, however long the device was gone.
		for (int64_t left = block.lostFrames; left > 0;) {
			const int64_t piece = std::min<int64_t>(left, audioRate_);
			silence_.assign(static_cast<size_t>(piece * ch), 0);
			if (Status s = take_->writeAudio(silence_); !s) {
				failTake(s.error());
				return n;
			}
			audioWritten_ += piece;
			left -= piece;
		}
	}
	const int64_t allowed =
	        static_cast<int64_t>(std::llround(static_cast<double>(limitNs - audioStartNs_) *
	                                          audioRate_ / 1e9)) -
	        audioWritten_;
	const int64_t to = std::clamp<int64_t>(from + allowed, from, n);
	if (to > from) {
		if (Status s = take_->writeAudio(
		            std::span<const int16_t>(block.samples)
		                    .subspan(static_cast<size_t>(from * ch),
		                             static_cast<size_t>((to - from) * ch)));
		    !s) {
			failTake(s.error());
			return n;
		}
		audioWritten_ += to - from;
	}
	return to;
}

bool TakeRecorder::audioReached(int64_t ns) const
{
	if (!audioStarted_)
		return false;
	const double end = static_cast<double>(audioStartNs_) +
	                   static_cast<double>(audioWritten_) * 1e9 / audioRate_;
	return end + 0.5e9 / audioRate_ >= static_cast<double>(ns);
}

void TakeRecorder::failTake(const Error &error)
{
	if (takeFaulted_)
		return;
	takeFaulted_ = true;
	takeFault_ = error.message();
	TH_LOG(TakeRecorder, Error) << error.message();
}

void TakeRecorder::deliver(TakeResult result, bool requested)
{
	{
		std::lock_guard lock(mutex_);
		if (requested)
			result_ = std::move(result);
		else
			autoResult_ = std::move(result);
		takeOpen_ = false;
		endRequested_ = false;
		discardRequested_ = false;
		state_ = RecorderState::Idle;
		stats_.state = state_;
	}
	resultReady_.notify_all();
}

void TakeRecorder::finishTake(bool requested)
{
	// Audio past the take's end may open the next one.
	while (!heldAudio_.empty()) {
		keepForNextTake(std::move(heldAudio_.front()));
		heldAudio_.pop_front();
	}
	TakeResult r;
	r.id = stats().takeId;
	r.frames = take_->frameCount();
	r.audioFrames = take_->audioFrames();
	r.dropped = takeDropped_;
	r.seconds = static_cast<double>(r.frames) / corpus_.info().fps;
	if (r.frames == 0) {
		take_->abandon();
		r.error = takeFaulted_ ? takeFault_ : "no frames were captured";
		take_.reset();
		deliver(std::move(r), requested);
		return;
	}
	Status s = take_->commit();
	if (s) {
		r.committed = true;
		if (takeFaulted_)
			r.error = "the take ended early: " + takeFault_;
	} else {
		// The files stay in the partial folder (closed by the writer's
		// destructor); a repair cuts audio and video to one length, as a
		// repair after a crash would.
		take_.reset();
		Result<TakeRepair> repaired = repairPartialTake(corpus_, r.id);
		const std::string why = takeFaulted_ ? takeFault_ : s.error().message();
		if (repaired && (repaired->removed || repaired->framesKept == 0)) {
			r.frames = 0;
			r.audioFrames = 0;
			r.seconds = 0;
			r.error = "the take ended early: " + why + "; nothing of it could be kept";
		} else if (repaired) {
			r.committed = true;
			r.frames = repaired->framesKept;
			r.audioFrames = repaired->audioFramesKept;
			r.seconds = repaired->seconds;
			r.error = "the take ended early: " + why + "; kept the " +
			          std::to_string(repaired->framesKept) + " frames written whole";
		} else {
			r.error = why + "; " + repaired.error().message() +
			          " (`talkinghead corpus repair` finishes it later)";
		}
	}
	take_.reset();
	deliver(std::move(r), requested);
}

} // namespace th
