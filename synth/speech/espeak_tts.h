#pragma once

// Text to speech with phone timing, through espeak-ng: the TTS front end of the
// synthesiser (text -> phones + durations, ARCHITECTURE.md) and the voice of the
// synthetic fixture corpus. espeak-ng reports a phoneme event at the start of
// every phoneme; each phone ends where the next begins.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "platform/error.h"
#include "platform/htk_label.h"
#include "synth/speech/phone_set.h"

namespace th {

struct Utterance {
	int sampleRate = 0;
	std::vector<int16_t> audio; // mono S16
	// ARPAbet phones, contiguous: the first starts at 0, the last ends at the end
	// of the audio; pauses and leading/trailing silence are "sil".
	std::vector<Label> phones;
};

// One espeak-ng phoneme event: its mnemonic and the sample it starts at;
// `wordStart` when it is the first phoneme after a word event.
struct EspeakPhoneme {
	std::string name;
	int64_t sample = 0;
	bool wordStart = false;
};

// Turn espeak-ng phoneme events into contiguous ARPAbet labels covering
// [0, sampleCount) (see fromEspeak() for the names). An r that espeak emits
// after a vowel that already carries it in the same word ("e@ r") is dropped,
// a phoneme that stands for two phones is split into equal halves, a phoneme
// espeak gives no time (l inside a vowel's transition) shares the time of the
// phone before it, and runs of pauses become one sil. Errors: a name without mapping, events out of
// order, sampleCount or sampleRate not positive.
Result<std::vector<Label>> espeakPhonemesToLabels(std::span<const EspeakPhoneme> phonemes,
                                                  int64_t sampleCount, int sampleRate);

// espeak-ng keeps its state in process globals. Any number of EspeakTts may
// exist, in any threads: they share one engine (started by the first create()
// and kept until the process exits, as espeak-ng 1.51 cannot be restarted) and
// every call holds a process-wide lock, so calls are serialised; each call
// selects its own voice and parameters.
//
// Output is deterministic: a fixed voice variant, speaking rate, pitch, range,
// volume and word gap, and no announcing of punctuation or capitals, so the same
// text gives byte-identical audio and labels on the same espeak-ng build,
// whatever was spoken before in the process. The variant matters: espeak-ng
// 1.51 perturbs the pitch of most voices ("flutter") from a counter that is
// never reset, and alternates harmonic signs for "roughness" from a flag that
// carries over, so their output depends on what was synthesised before; a
// voice given without a variant therefore gets kSteadyVariant, which has
// neither.
class EspeakTts
{
public:
	static constexpr int kDefaultRate = 175; // words per minute (espeakRATE_NORMAL)
	static constexpr const char *kSteadyVariant = "michel";

	// `voice` as espeak-ng names it: a language ("en-us", which becomes
	// "en-us+michel") or a language and variant ("en-us+shelby", used as it
	// is; only variants with "flutter 0" and "roughness 0" and without Klatt
	// synthesis are deterministic). `wordsPerMinute` in [80, 450]. Errors: NotFound for an
	// unknown voice, Device when espeak-ng cannot start (no espeak-ng-data),
	// InvalidArgument for a rate out of range.
	static Result<std::unique_ptr<EspeakTts>> create(const std::string &voice = "en-us",
	                                                 int wordsPerMinute = kDefaultRate);
	~EspeakTts();

	EspeakTts(const EspeakTts &) = delete;
	EspeakTts &operator=(const EspeakTts &) = delete;

	// The voice in use, variant included ("en-us+michel").
	const std::string &voice() const { return voice_; }
	int sampleRate() const { return sampleRate_; }

	// Speak `text` (UTF-8, plain text: no SSML). Empty or blank text, or text
	// with a NUL byte, is InvalidArgument.
	Result<Utterance> speak(const std::string &text);

	// The phones espeak-ng's translator gives `text`, pauses left out, without
	// synthesising audio (some 20 µs a word): what speak() labels, for
	// checking a lexicon against the voice. Same errors as speak().
	Result<std::vector<Phone>> pronounce(const std::string &text);

private:
	EspeakTts(std::string voice, int wordsPerMinute, int sampleRate);

	std::string voice_;
	int wordsPerMinute_;
	int sampleRate_;
};

} // namespace th
