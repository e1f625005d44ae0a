#pragma once

// The voice of `talkinghead live --drive text`: lines of text, spoken with
// espeak-ng one after another, as an audio stream (silence between lines and
// while nothing is to be said), and the phones of what is spoken, known from
// the moment a line is taken up, before its sound is heard. The pipeline reads
// the stream as it reads a microphone (audioSource()); the text driver
// (live/text_driver.h) reads the phones.
//
// A line is synthesised when it is said (say(), on the caller's thread). The
// stream takes it up at once; its sound starts `leadSeconds` after the line
// before it ends, or after the stream's position when it had nothing left to
// say: the lead is what lets the face move towards a line's first phone
// before it sounds, as a speaker's does, and it is the silence between lines.
// The stream ends the lead after its last line.
//
// Paced, the stream runs at its sample rate on CLOCK_MONOTONIC, silent when
// there is nothing to say, and ends once close() was called and every line is
// spoken. Unpaced (a replay processed in full), it never makes silence of its
// own: at the end of what it has to say it waits for a line, or for close(),
// so the same lines give the same stream, sample for sample, however fast
// they were said and however it is read.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "capture/audio_source.h"
#include "platform/error.h"
#include "platform/htk_label.h"
#include "synth/speech/espeak_tts.h"

namespace th {

struct SpokenTextOptions {
	std::string voice = "en-us"; // as EspeakTts::create() takes it
	int wordsPerMinute = EspeakTts::kDefaultRate;
	double leadSeconds = 0.3;
	bool paced = true;
	// Lines said and not yet spoken (waiting or sounding) before say()
	// refuses more: what the voice holds in memory.
	size_t maxQueuedLines = 64;
	// The longest line, in bytes.
	size_t maxLineBytes = 2000;
};

// One line on the stream's time line: its first sample frame and its phones,
// in seconds from that sample.
struct SpokenLine {
	int64_t startFrame = 0;
	int64_t frames = 0;
	std::vector<Label> phones;
	std::string text;
};

class SpokenText : public std::enable_shared_from_this<SpokenText>
{
public:
	// Errors: as EspeakTts::create(); InvalidArgument for a lead that is
	// negative or over 10 s, or a zero queue.
	static Result<std::shared_ptr<SpokenText>> create(const SpokenTextOptions &options);
	~SpokenText();
	SpokenText(const SpokenText &) = delete;
	SpokenText &operator=(const SpokenText &) = delete;

	const SpokenTextOptions &options() const { return options_; }
	const std::string &voice() const { return tts_->voice(); }
	int sampleRate() const { return tts_->sampleRate(); }

	// Synthesises `line` and queues it. Errors: InvalidArgument for blank or
	// too long text, a NUL byte, a line after close(); Transient when
	// maxQueuedLines lines are waiting or sounding (try again once the
	// stream has spoken one).
	Status say(const std::string &line);
	// No more lines: the stream ends once every queued line is spoken.
	void close();

	// The stream; one per SpokenText (a second call is an empty pointer).
	std::unique_ptr<AudioSource> audioSource();

	// The lines the stream has taken up that start before sample frame
	// `beforeFrame`, oldest first, from the first one that ends after
	// `sinceFrame`; older ones are forgotten (ask with `sinceFrame` not
	// going backwards). Copied into the first elements of `out`, whose
	// storage is reused (`out` grows when it must, and never shrinks); the
	// number copied is returned. The text comes too with `withText`.
	size_t linesBetween(int64_t sinceFrame, int64_t beforeFrame, std::vector<SpokenLine> &out,
	                    bool withText = false);

	// Lines said and not yet spoken to their end.
	size_t queued() const;

private:
	class Source;
	SpokenText(const SpokenTextOptions &options, std::unique_ptr<EspeakTts> tts);

	// The stream's side: up to `maxFrames` sample frames of sound into
	// `block`; false once the stream has ended. Waits (for the pace, or
	// unpaced for a line) until `deadlineNs`, or until interrupted.
	Result<bool> fill(AudioBlock &block, size_t maxFrames, int64_t deadlineNs);
	void takeUpLocked();
	void interrupt();

	SpokenTextOptions options_;
	std::unique_ptr<EspeakTts> tts_;

	mutable std::mutex mutex_; // guards what follows
	bool sourceTaken_ = false;
	std::condition_variable changed_;
	std::deque<Utterance> queue_;   // said, not taken up
	std::deque<std::string> texts_; // theirs
	// The sound of the lines taken up and not yet past, in order.
	struct Sound {
		int64_t startFrame = 0;
		std::vector<int16_t> samples;
	};
	std::deque<Sound> sound_;
	int64_t lastEnd_ = 0;             // where the last line taken up ends (0 before any)
	std::deque<SpokenLine> timeline_; // every line taken up, until forgotten
	int64_t position_ = 0;            // the stream's next sample frame
	int64_t startNs_ = 0;             // CLOCK_MONOTONIC of sample frame 0 (paced)
	bool closed_ = false, interrupted_ = false, ended_ = false;
};

} // namespace th
