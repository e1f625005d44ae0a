#include "live/text_driver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "platform/clock.h"
#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(TextDriver)

TextDriver::TextDriver(const Codebook &codebook, std::shared_ptr<SpokenText> voice,
                       const TextDriverOptions &options, IncrementalSynthesiser synthesiser)
        : codebook_(codebook), voice_(std::move(voice)), options_(options),
          synthesiser_(std::move(synthesiser))
{}

TextDriver::~TextDriver() = default;

Result<std::unique_ptr<TextDriver>> TextDriver::create(const Codebook &codebook,
                                                       const FaceModel &model,
                                                       std::shared_ptr<SpokenText> voice,
                                                       const TextDriverOptions &options)
{
	if (codebook.modelFingerprint() != model.fingerprint() ||
	    codebook.shapeParams() != model.shape().numParams() ||
	    codebook.appearanceParams() != model.appearance().numParams())
		return Error{ ErrorCode::InvalidArgument,
			      "--drive text: the codebook was built with another face model "
			      "(fingerprint " +
			              std::to_string(codebook.modelFingerprint()) +
			              ", the model's " + std::to_string(model.fingerprint()) +
			              ")" };
	if (!voice)
		return Error{ ErrorCode::InvalidArgument, "--drive text: no voice" };
	// A line must be known before its start comes into the look-ahead, or
	// the frames would depend on when it was typed.
	if (options.lossless && !(options.maxAheadSeconds > 0))
		return Error{ ErrorCode::InvalidArgument,
			      "--drive text: the sound may run ahead by a positive time" };
	if (voice->options().leadSeconds + 1e-9 < options.synthesis.lagSeconds)
		return Error{
			ErrorCode::InvalidArgument,
			"--drive text: the voice's lead (" +
			        std::to_string(std::lround(voice->options().leadSeconds * 1000)) +
			        " ms) is shorter than the look-ahead (" +
			        std::to_string(std::lround(options.synthesis.lagSeconds * 1000)) +
			        " ms)"
		};
	Result<IncrementalSynthesiser> s =
	        IncrementalSynthesiser::create(codebook, options.synthesis);
	if (!s)
		return s.error();
	return std::unique_ptr<TextDriver>(
	        new TextDriver(codebook, std::move(voice), options, std::move(*s)));
}

std::string TextDriver::describe() const
{
	std::ostringstream o;
	o << "text: espeak-ng " << voice_->voice() << ", " << codebook_.takes().size()
	  << "-take codebook, look-ahead " << std::lround(options_.synthesis.lagSeconds * 1000)
	  << " ms";
	return o.str();
}

Status TextDriver::start(const AudioFormat &format)
{
	if (format.sampleRate <= 0 || format.channels <= 0)
		return Error{ ErrorCode::InvalidArgument, "--drive text: the audio has no format" };
	if (format.sampleRate != voice_->sampleRate())
		return Error{ ErrorCode::InvalidArgument,
			      "--drive text: the audio is at " + std::to_string(format.sampleRate) +
			              " Hz, the voice at " + std::to_string(voice_->sampleRate()) };
	format_ = format;
	lagFrames_ = std::llround(options_.synthesis.lagSeconds * format.sampleRate);
	synthesiser_.reset();
	std::lock_guard lock(mutex_);
	times_.clear();
	heardAny_ = ended_ = interrupted_ = finished_ = false;
	heardFrames_ = madeUpTo_ = 0;
	readyNext_ = readyCount_ = 0;
	return {};
}

void TextDriver::audio(const AudioBlock &block)
{
	if (block.samples.empty() || format_.channels <= 0)
		return;
	{
		std::unique_lock lock(mutex_);
		if (options_.lossless) {
			const int64_t ahead =
			        std::llround(options_.maxAheadSeconds * format_.sampleRate);
			room_.wait(lock, [&] {
				return interrupted_ || !heardAny_ ||
				       heardFrames_ - madeUpTo_ < ahead;
			});
		}
		if (!heardAny_) {
			heardAny_ = true;
			streamFirstFrame_ = block.firstFrame;
		}
		times_.add(block, format_.channels, monotonicNs());
		heardFrames_ = block.firstFrame +
		               static_cast<int64_t>(block.frames(format_.channels)) -
		               streamFirstFrame_;
	}
	heard_.notify_one();
}

void TextDriver::audioEnded()
{
	{
		std::lock_guard lock(mutex_);
		ended_ = true;
	}
	heard_.notify_one();
}

void TextDriver::interrupt()
{
	{
		std::lock_guard lock(mutex_);
		interrupted_ = true;
	}
	heard_.notify_all();
	room_.notify_all();
}

int64_t TextDriver::neededSample() const
{
	// The synthesiser's due instant is the frame's plus the lag; the sound is
	// needed up to the frame's own: the frame is made once that sample has
	// been heard.
	return synthesiser_.nextDueSample(format_.sampleRate) - lagFrames_;
}

void TextDriver::hypothesisUpTo(int64_t horizon)
{
	// Lines that ended before the frames still in the synthesiser's window
	// are settled there already.
	const double windowStart =
	        static_cast<double>(synthesiser_.framesEmitted()) / synthesiser_.fps() -
	        options_.synthesis.historySeconds - 1.0;
	// A line the voice takes up from now on starts after the horizon (its
	// lead is at least the look-ahead): the lines up to it are all known.
	const size_t lines = voice_->linesBetween(
	        streamFirstFrame_ + std::llround(windowStart * format_.sampleRate),
	        streamFirstFrame_ + horizon + 1, lines_);
	const double rate = format_.sampleRate;
	auto units = [&](int64_t frame) {
		return static_cast<int64_t>(
		        std::llround(static_cast<double>(frame - streamFirstFrame_) * 1e7 / rate));
	};
	size_t n = 0;
	auto put = [&](int64_t start, int64_t end, const std::string &name) {
		if (end <= start)
			return;
		if (n == hypothesis_.size())
			hypothesis_.emplace_back();
		Label &l = hypothesis_[n++];
		l.start = start;
		l.end = end;
		l.name = name;
	};
	static const std::string sil = "sil";
	int64_t at = 0;
	for (size_t i = 0; i < lines; ++i) {
		const SpokenLine &line = lines_[i];
		const int64_t offset = units(line.startFrame);
		put(at, offset, sil); // a gap is silence
		at = std::max(at, offset);
		for (const Label &p : line.phones) {
			put(std::max(at, offset + p.start), offset + p.end, p.name);
			at = std::max(at, offset + p.end);
		}
	}
	// Silence up to the horizon: the phone being heard is silence, not the
	// line's last phone drawn out.
	put(at, std::max(at, units(streamFirstFrame_ + horizon)), sil);
	hypothesis_.resize(n);
}

void TextDriver::collect()
{
	const int64_t count = synthesiser_.emittedCount();
	if (count <= 0)
		return;
	const Eigen::Index ts = codebook_.shapeParams(), ta = codebook_.appearanceParams();
	if (readyNext_ == readyCount_)
		readyNext_ = readyCount_ = 0;
	std::lock_guard lock(mutex_);
	for (int64_t i = 0; i < count; ++i) {
		if (readyCount_ == ready_.size())
			ready_.emplace_back();
		DrivenFace &d = ready_[readyCount_++];
		const int64_t f = synthesiser_.firstEmitted() + i;
		const std::span<const double> p = synthesiser_.emittedFrame(i);
		d.bs = Eigen::Map<const Eigen::VectorXd>(p.data(), ts);
		d.ba = Eigen::Map<const Eigen::VectorXd>(p.data() + ts, ta);
		d.index = f;
		d.seconds = static_cast<double>(f) / synthesiser_.fps();
		const int64_t sample =
		        std::llround(d.seconds * format_.sampleRate) + streamFirstFrame_;
		const AudioBlockTimes::Stamp stamp = times_.stamp(sample, format_.sampleRate);
		d.timestampNs = stamp.timestampNs;
		d.captureNs = stamp.captureNs;
	}
}

Result<bool> TextDriver::next(DrivenFace &out, int timeoutMs)
{
	while (readyNext_ == readyCount_) {
		if (finished_)
			return false;
		int64_t heard = 0;
		bool ended = false;
		{
			std::unique_lock lock(mutex_);
			const int64_t due = neededSample();
			heard_.wait_for(lock, std::chrono::milliseconds(timeoutMs), [&] {
				return interrupted_ || ended_ || heardFrames_ > due;
			});
			if (interrupted_)
				return false;
			heard = heardFrames_;
			ended = ended_;
			if (!ended && heard <= due)
				return Error{ ErrorCode::Timeout, "text driver: no frame yet" };
		}
		// One frame at a time, each planned with the phones known by its own
		// instant plus the look-ahead: the same whatever the blocks were.
		while (neededSample() < heard) {
			const int64_t horizon = synthesiser_.nextDueSample(format_.sampleRate);
			hypothesisUpTo(horizon);
			if (Status s = synthesiser_.update(
			            hypothesis_, static_cast<double>(horizon) / format_.sampleRate);
			    !s)
				return s.error();
			if (synthesiser_.emittedCount() == 0)
				return Error{ ErrorCode::Internal,
					      "text driver: frame " +
					              std::to_string(synthesiser_.framesEmitted()) +
					              " was due and not made" };
			collect();
		}
		{
			std::lock_guard lock(mutex_);
			madeUpTo_ = std::min(heard, neededSample());
		}
		room_.notify_all();
		// At the end: every frame before it is out.
		if (ended)
			finished_ = true;
	}
	out = ready_[readyNext_++]; // same sizes: Eigen reuses out's storage
	return true;
}

} // namespace th
