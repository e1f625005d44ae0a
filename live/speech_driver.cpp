#include "live/speech_driver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "platform/clock.h"
#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(SpeechDriver)

FaceDriver::~FaceDriver() = default;

SpeechDriver::SpeechDriver(const Codebook &codebook, const SpeechDriverOptions &options,
                           std::unique_ptr<PhoneRecognizer> recognizer,
                           IncrementalSynthesiser synthesiser)
        : codebook_(codebook), options_(options), recognizer_(std::move(recognizer)),
          synthesiser_(std::move(synthesiser))
{}

Result<std::unique_ptr<SpeechDriver>> SpeechDriver::create(const Codebook &codebook,
                                                           const FaceModel &model,
                                                           const SpeechDriverOptions &options)
{
	if (codebook.modelFingerprint() != model.fingerprint() ||
	    codebook.shapeParams() != model.shape().numParams() ||
	    codebook.appearanceParams() != model.appearance().numParams())
		return Error{ ErrorCode::InvalidArgument,
			      "--drive speech: the codebook was built with another face model "
			      "(fingerprint " +
			              std::to_string(codebook.modelFingerprint()) +
			              ", the model's " + std::to_string(model.fingerprint()) +
			              ")" };
	if (!(options.ringSeconds > 0) || options.frameQueue == 0)
		return Error{ ErrorCode::InvalidArgument,
			      "--drive speech: the audio ring and the frame queue need room" };
	Result<IncrementalSynthesiser> s =
	        IncrementalSynthesiser::create(codebook, options.synthesis);
	if (!s)
		return s.error();
	Result<std::unique_ptr<PhoneRecognizer>> r = PhoneRecognizer::create(options.recognizer);
	if (!r)
		return r.error();
	return std::unique_ptr<SpeechDriver>(
	        new SpeechDriver(codebook, options, std::move(*r), std::move(*s)));
}

SpeechDriver::~SpeechDriver()
{
	interrupt();
	if (thread_.joinable())
		thread_.join();
}

std::string SpeechDriver::describe() const
{
	std::ostringstream o;
	o << "speech: phone recogniser";
	if (options_.recognizer.modelDir != fs::path(kPocketsphinxModelDir))
		o << " (acoustic model " << options_.recognizer.modelDir.string() << ")";
	o << ", " << codebook_.takes().size() << "-take codebook, lag "
	  << std::lround(options_.synthesis.lagSeconds * 1000) << " ms";
	return o.str();
}

Status SpeechDriver::start(const AudioFormat &format)
{
	if (thread_.joinable())
		return Error{ ErrorCode::InvalidArgument, "speech driver: already started" };
	if (format.sampleRate <= 0 || format.channels <= 0)
		return Error{ ErrorCode::InvalidArgument,
			      "--drive speech: the audio source has no format" };
	format_ = format;
	if (Status s = recognizer_->start(format.sampleRate, format.channels); !s)
		return s;
	synthesiser_.reset();
	ring_.assign(static_cast<size_t>(std::ceil(options_.ringSeconds * format.sampleRate)) *
	                     static_cast<size_t>(format.channels),
	             0);
	faces_.assign(options_.frameQueue, {});
	for (Emitted &e : faces_) {
		e.face.bs = Eigen::VectorXd::Zero(codebook_.shapeParams());
		e.face.ba = Eigen::VectorXd::Zero(codebook_.appearanceParams());
	}
	// Ten milliseconds at a time, as the recogniser's frames come.
	chunk_.reserve(static_cast<size_t>(std::max(1, format.sampleRate / 100)) *
	               static_cast<size_t>(format.channels));
	thread_ = std::thread([this] { run(); });
	return {};
}

void SpeechDriver::audio(const AudioBlock &block)
{
	const size_t ch = static_cast<size_t>(format_.channels);
	if (ring_.empty() || block.samples.empty())
		return;
	{
		std::unique_lock lock(mutex_);
		if (options_.lossless)
			roomReady_.wait(lock, [&] {
				return interrupted_ ||
				       ring_.size() - ringSize_ >=
				               std::min(ring_.size(), block.samples.size());
			});
		if (ended_)
			return;
		if (!heardAny_) {
			heardAny_ = true;
			streamFirstFrame_ = ringFirstFrame_ = block.firstFrame;
		}
		auto put = [&](int16_t v) {
			if (ringSize_ == ring_.size()) {
				// The recogniser is that far behind: its oldest audio goes
				// (it hears silence in its place, so its time stays the
				// audio's).
				ringStart_ = (ringStart_ + ch) % ring_.size();
				ringSize_ -= ch;
				ringFirstFrame_ += 1;
				lostFrames_ += 1;
			}
			ring_[(ringStart_ + ringSize_) % ring_.size()] = v;
			++ringSize_;
		};
		// A block after a gap (a device overrun) comes after silence as long
		// as the gap, up to what the ring holds.
		const int64_t expected = ringFirstFrame_ + static_cast<int64_t>(ringSize_ / ch);
		const int64_t gap = block.firstFrame - expected;
		const int64_t fill =
		        std::min<int64_t>(gap, static_cast<int64_t>(ring_.size() / ch));
		for (int64_t i = 0; i < fill * static_cast<int64_t>(ch); ++i)
			put(0);
		if (gap > fill) { // longer than the ring: the ring is all silence
			ringFirstFrame_ += gap - fill;
			lostFrames_ += gap - fill;
		}
		times_.add(block, format_.channels, monotonicNs());
		for (int16_t v : block.samples)
			put(v);
	}
	audioReady_.notify_one();
}

void SpeechDriver::audioEnded()
{
	{
		std::lock_guard lock(mutex_);
		ended_ = true;
	}
	audioReady_.notify_one();
}

void SpeechDriver::interrupt()
{
	{
		std::lock_guard lock(mutex_);
		interrupted_ = true;
	}
	audioReady_.notify_one();
	faceReady_.notify_all();
	roomReady_.notify_all();
}

uint64_t SpeechDriver::dropped() const
{
	std::lock_guard lock(mutex_);
	return droppedFaces_;
}

double SpeechDriver::audioLostSeconds() const
{
	std::lock_guard lock(mutex_);
	return format_.sampleRate > 0 ? static_cast<double>(lostFrames_) / format_.sampleRate : 0;
}

void SpeechDriver::run()
{
	const size_t ch = static_cast<size_t>(format_.channels);
	const size_t step = chunk_.capacity();
	for (;;) {
		bool last = false;
		{
			std::unique_lock lock(mutex_);
			audioReady_.wait(
			        lock, [this] { return ringSize_ > 0 || ended_ || interrupted_; });
			if (interrupted_)
				break;
			// Audio the ring lost comes as silence first.
			const int64_t missing = ringFirstFrame_ - (streamFirstFrame_ + fedFrames_);
			// No chunk runs past the sample at which the next frame is due:
			// the hypothesis is asked for there, whatever the blocks were
			// (the same audio drives the same frames).
			const size_t toDue =
			        static_cast<size_t>(std::max<int64_t>(
			                1, synthesiser_.nextDueSample(format_.sampleRate) -
			                           fedFrames_)) *
			        ch;
			if (missing > 0) {
				chunk_.assign(std::min({ step, static_cast<size_t>(missing) * ch,
				                         toDue }),
				              0);
			} else {
				const size_t n = std::min({ step, ringSize_, toDue });
				chunk_.resize(n);
				for (size_t i = 0; i < n; ++i)
					chunk_[i] = ring_[(ringStart_ + i) % ring_.size()];
				ringStart_ = (ringStart_ + n) % ring_.size();
				ringSize_ -= n;
				ringFirstFrame_ += static_cast<int64_t>(n / ch);
			}
			roomReady_.notify_one();
			last = ended_ && ringSize_ == 0 &&
			       ringFirstFrame_ <= streamFirstFrame_ + fedFrames_ +
			                                  static_cast<int64_t>(chunk_.size() / ch);
		}
		if (Status s = feedAndEmit(chunk_, last); !s) {
			TH_LOG(SpeechDriver, Error) << s.error().message();
			std::lock_guard lock(mutex_);
			error_ = s.error();
			done_ = true;
			faceReady_.notify_all();
			return;
		}
		if (last)
			break;
	}
	std::lock_guard lock(mutex_);
	done_ = true;
	faceReady_.notify_all();
}

Status SpeechDriver::feedAndEmit(std::span<const int16_t> samples, bool last)
{
	const size_t ch = static_cast<size_t>(format_.channels);
	if (!samples.empty()) {
		if (Status s = recognizer_->feed(samples); !s)
			return s;
		fedFrames_ += static_cast<int64_t>(samples.size() / ch);
	}
	const double heard = static_cast<double>(fedFrames_) / format_.sampleRate;
	if (last) {
		Result<std::vector<Label>> final = recognizer_->finish();
		if (!final)
			return final.error();
		if (Status s = synthesiser_.finish(*final, heard); !s)
			return s;
		pushEmitted();
		return {};
	}
	if (fedFrames_ < synthesiser_.nextDueSample(format_.sampleRate))
		return {};
	hypothesis_ = recognizer_->hypothesis();
	if (Status s = synthesiser_.update(hypothesis_, heard); !s)
		return s;
	pushEmitted();
	return {};
}

void SpeechDriver::pushEmitted()
{
	const int64_t count = synthesiser_.emittedCount();
	if (count == 0)
		return;
	const Eigen::Index ts = codebook_.shapeParams(), ta = codebook_.appearanceParams();
	{
		std::unique_lock lock(mutex_);
		for (int64_t i = 0; i < count; ++i) {
			if (options_.lossless)
				roomReady_.wait(lock, [this] {
					return interrupted_ || facesSize_ < faces_.size();
				});
			const int64_t f = synthesiser_.firstEmitted() + i;
			const double seconds = static_cast<double>(f) / synthesiser_.fps();
			const int64_t sample =
			        std::llround(seconds * format_.sampleRate) + streamFirstFrame_;
			const AudioBlockTimes::Stamp stamp =
			        times_.stamp(sample, format_.sampleRate);
			if (facesSize_ == faces_.size()) {
				facesStart_ = (facesStart_ + 1) % faces_.size();
				--facesSize_;
				++droppedFaces_;
			}
			DrivenFace &d = faces_[(facesStart_ + facesSize_) % faces_.size()].face;
			const std::span<const double> p = synthesiser_.emittedFrame(i);
			d.bs = Eigen::Map<const Eigen::VectorXd>(p.data(), ts);
			d.ba = Eigen::Map<const Eigen::VectorXd>(p.data() + ts, ta);
			d.index = f;
			d.seconds = seconds;
			d.timestampNs = stamp.timestampNs;
			d.captureNs = stamp.captureNs;
			++facesSize_;
		}
	}
	faceReady_.notify_all();
}

Result<bool> SpeechDriver::next(DrivenFace &out, int timeoutMs)
{
	std::unique_lock lock(mutex_);
	faceReady_.wait_for(lock, std::chrono::milliseconds(timeoutMs),
	                    [this] { return facesSize_ > 0 || done_ || interrupted_; });
	if (facesSize_ > 0) {
		out = faces_[facesStart_].face; // same sizes: Eigen reuses out's storage
		facesStart_ = (facesStart_ + 1) % faces_.size();
		--facesSize_;
		lock.unlock();
		roomReady_.notify_all();
		return true;
	}
	if (error_)
		return *error_;
	if (done_ || interrupted_)
		return false;
	return Error{ ErrorCode::Timeout, "speech driver: no frame yet" };
}

} // namespace th
