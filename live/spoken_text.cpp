#include "live/spoken_text.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "platform/clock.h"
#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(SpokenText)

// The stream, as the pipeline reads it.
class SpokenText::Source : public AudioSource
{
public:
	explicit Source(std::shared_ptr<SpokenText> text)
	        : text_(std::move(text)), format_{ text_->sampleRate(), 1 },
	          uri_("text:espeak-ng/" + text_->voice())
	{}
	const AudioFormat &format() const override { return format_; }
	Result<bool> read(AudioBlock &block, size_t maxFrames) override
	{
		return text_->fill(block, maxFrames, INT64_MAX);
	}
	Result<bool> readUntil(AudioBlock &block, size_t maxFrames, int64_t deadlineNs) override
	{
		return text_->fill(block, maxFrames, deadlineNs);
	}
	void interrupt() override { text_->interrupt(); }
	const std::string &uri() const override { return uri_; }

private:
	std::shared_ptr<SpokenText> text_;
	AudioFormat format_;
	std::string uri_;
};

SpokenText::SpokenText(const SpokenTextOptions &options, std::unique_ptr<EspeakTts> tts)
        : options_(options), tts_(std::move(tts))
{}

SpokenText::~SpokenText() = default;

Result<std::shared_ptr<SpokenText>> SpokenText::create(const SpokenTextOptions &options)
{
	if (!(options.leadSeconds >= 0 && options.leadSeconds <= 10))
		return Error{ ErrorCode::InvalidArgument,
			      "--drive text: the lead must be 0 to 10 s" };
	if (options.maxQueuedLines == 0 || options.maxLineBytes == 0)
		return Error{ ErrorCode::InvalidArgument,
			      "--drive text: the line queue needs room" };
	Result<std::unique_ptr<EspeakTts>> tts =
	        EspeakTts::create(options.voice, options.wordsPerMinute);
	if (!tts)
		return tts.error();
	return std::shared_ptr<SpokenText>(new SpokenText(options, std::move(*tts)));
}

std::unique_ptr<AudioSource> SpokenText::audioSource()
{
	std::lock_guard lock(mutex_);
	if (sourceTaken_)
		return {};
	sourceTaken_ = true;
	// The stream keeps its voice alive.
	return std::make_unique<Source>(shared_from_this());
}

Status SpokenText::say(const std::string &line)
{
	if (line.size() > options_.maxLineBytes)
		return Error{ ErrorCode::InvalidArgument,
			      "--drive text: a line of " + std::to_string(line.size()) +
			              " bytes (at most " + std::to_string(options_.maxLineBytes) +
			              ")" };
	{
		std::lock_guard lock(mutex_);
		if (closed_)
			return Error{ ErrorCode::InvalidArgument,
				      "--drive text: the text has ended" };
		if (queue_.size() + sound_.size() >= options_.maxQueuedLines)
			return Error{ ErrorCode::Transient,
				      "--drive text: " +
				              std::to_string(queue_.size() + sound_.size()) +
				              " lines are waiting to be spoken already" };
	}
	// Synthesised outside the lock: the stream goes on meanwhile.
	Result<Utterance> u = tts_->speak(line);
	if (!u)
		return u.error();
	if (u->audio.empty() || u->phones.empty())
		return Error{ ErrorCode::InvalidArgument,
			      "--drive text: espeak-ng made no sound of '" + line + "'" };
	{
		std::lock_guard lock(mutex_);
		if (closed_)
			return Error{ ErrorCode::InvalidArgument,
				      "--drive text: the text has ended" };
		queue_.push_back(std::move(*u));
		texts_.push_back(line);
	}
	changed_.notify_all();
	return {};
}

void SpokenText::close()
{
	{
		std::lock_guard lock(mutex_);
		closed_ = true;
	}
	changed_.notify_all();
}

void SpokenText::interrupt()
{
	{
		std::lock_guard lock(mutex_);
		interrupted_ = true;
	}
	changed_.notify_all();
}

size_t SpokenText::queued() const
{
	std::lock_guard lock(mutex_);
	return queue_.size() + sound_.size();
}

void SpokenText::takeUpLocked()
{
	const int64_t lead = std::llround(options_.leadSeconds * sampleRate());
	while (!queue_.empty()) {
		Utterance &u = queue_.front();
		SpokenLine line;
		line.startFrame = std::max(position_, lastEnd_) + lead;
		line.frames = static_cast<int64_t>(u.audio.size());
		line.phones = std::move(u.phones);
		line.text = std::move(texts_.front());
		lastEnd_ = line.startFrame + line.frames;
		sound_.push_back({ line.startFrame, std::move(u.audio) });
		TH_LOG(SpokenText, Debug)
		        << "line at sample " << line.startFrame << ": " << line.text;
		timeline_.push_back(std::move(line));
		queue_.pop_front();
		texts_.pop_front();
	}
	// Lines long past are forgotten even if nobody asks for them.
	const int64_t keep = position_ - 60 * static_cast<int64_t>(sampleRate());
	while (timeline_.size() > 1 &&
	       timeline_.front().startFrame + timeline_.front().frames < keep)
		timeline_.pop_front();
}

Result<bool> SpokenText::fill(AudioBlock &block, size_t maxFrames, int64_t deadlineNs)
{
	const int rate = sampleRate();
	const int64_t lead = std::llround(options_.leadSeconds * rate);
	std::unique_lock lock(mutex_);
	if (options_.paced && startNs_ == 0)
		startNs_ = monotonicNs();
	size_t frames = std::max<size_t>(1, maxFrames);
	for (;;) {
		if (interrupted_) {
			interrupted_ = false;
			return Error{ ErrorCode::Timeout, "text: interrupted" };
		}
		if (ended_)
			return false;
		takeUpLocked();
		const bool idle = position_ >= lastEnd_;
		if (idle && closed_) {
			// The lead after the last line, then the end.
			const int64_t end = timeline_.empty() && sound_.empty() && lastEnd_ == 0
			                            ? position_
			                            : lastEnd_ + lead;
			if (position_ >= end) {
				ended_ = true;
				return false;
			}
			frames = std::min<size_t>(frames, static_cast<size_t>(end - position_));
		} else if (idle && !options_.paced) {
			// Unpaced, silence of its own would depend on how fast lines
			// come: the stream waits for one.
			if (deadlineNs == INT64_MAX)
				changed_.wait(lock);
			else if (changed_.wait_for(lock, std::chrono::nanoseconds(std::max<int64_t>(
			                                         0, deadlineNs - monotonicNs()))) ==
			         std::cv_status::timeout)
				return Error{ ErrorCode::Timeout, "text: nothing to say yet" };
			continue;
		} else if (!idle && !options_.paced) {
			// A block stops where the sound to say does: the stream waits
			// there, whatever the reader's block size.
			frames =
			        std::min<size_t>(frames, static_cast<size_t>(lastEnd_ - position_));
		}
		if (options_.paced) {
			// A block is released when its last sample is due.
			const int64_t dueNs =
			        startNs_ +
			        static_cast<int64_t>(std::llround(
			                static_cast<double>(position_ +
			                                    static_cast<int64_t>(frames)) *
			                1e9 / rate));
			const int64_t now = monotonicNs();
			if (now < dueNs) {
				if (deadlineNs <= now)
					return Error{ ErrorCode::Timeout,
						      "text: the next block is not due" };
				changed_.wait_for(lock, std::chrono::nanoseconds(
				                                std::min(dueNs, deadlineNs) - now));
				continue;
			}
		}
		break;
	}
	// The lines' sound where it overlaps this block, silence elsewhere.
	block.samples.assign(frames, 0);
	const int64_t blockEnd = position_ + static_cast<int64_t>(frames);
	for (const Sound &sound : sound_) {
		const int64_t from = std::max(position_, sound.startFrame);
		const int64_t to = std::min(
		        blockEnd, sound.startFrame + static_cast<int64_t>(sound.samples.size()));
		for (int64_t f = from; f < to; ++f)
			block.samples[static_cast<size_t>(f - position_)] =
			        sound.samples[static_cast<size_t>(f - sound.startFrame)];
	}
	while (!sound_.empty() &&
	       sound_.front().startFrame + static_cast<int64_t>(sound_.front().samples.size()) <=
	               blockEnd)
		sound_.pop_front();
	block.firstFrame = position_;
	block.lostFrames = 0;
	block.clock = AudioClock::Media;
	block.timestampNs =
	        static_cast<int64_t>(std::llround(static_cast<double>(position_) * 1e9 / rate));
	position_ = blockEnd;
	return true;
}

size_t SpokenText::linesBetween(int64_t sinceFrame, int64_t beforeFrame,
                                std::vector<SpokenLine> &out, bool withText)
{
	std::lock_guard lock(mutex_);
	while (!timeline_.empty() &&
	       timeline_.front().startFrame + timeline_.front().frames <= sinceFrame)
		timeline_.pop_front();
	size_t n = 0;
	for (const SpokenLine &l : timeline_) {
		if (l.startFrame >= beforeFrame)
			break;
		if (n == out.size())
			out.emplace_back();
		SpokenLine &o = out[n++];
		o.startFrame = l.startFrame;
		o.frames = l.frames;
		o.phones.assign(l.phones.begin(), l.phones.end());
		if (withText)
			o.text = l.text;
	}
	return n;
}

} // namespace th
