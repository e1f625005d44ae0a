#pragma once

// Phone recognition, streaming: pocketsphinx's phone-loop decoder (its
// allphone search, with Debian's en-us phone language model as the phone
// n-gram) on audio fed as it comes, the speech-driven avatar's ear. After
// each feed, the best phones so far with their times: what the synthesis
// looks ahead into, and which later audio may still revise near its end.

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"
#include "platform/htk_label.h"
#include "synth/speech/forced_aligner.h"

namespace th {

// Where Debian's pocketsphinx-en-us puts the phone language model.
inline constexpr std::string_view kPocketsphinxPhoneLm =
        "/usr/share/pocketsphinx/model/en-us/en-us-phone.lm.bin";

struct PhoneRecognizerOptions {
	fs::path modelDir{ kPocketsphinxModelDir };
	fs::path phoneLm{ kPocketsphinxPhoneLm };
	// Chosen on a fixture session made for it (`fixture --takes 20 --seed
	// 21`), never on the committed corpus the figures are reported on.
	//
	// Context-independent phones (pocketsphinx's -allphone_ci): the phone
	// loop scores each phone's own model rather than every triphone, which
	// is both better and far cheaper here: a phone error rate of 0.566 at
	// 0.04 times real time, against 0.746 at 0.23 times with triphones (beam
	// 1e-10; their best, 0.704 at a beam of 1e-20, needed 2.5 times real
	// time). With them the beam no longer matters: 1e-15 to 1e-40 gave the
	// same phones; 1e-20 is pocketsphinx's advice for phone recognition.
	// The language weight of 2 is pocketsphinx's advice too; 1, 3 and 5
	// gave 0.601, 0.556 and 0.582 (3 is within noise of 2, and its partial
	// hypotheses settle later: 0.982 against 0.999 at 250 ms).
	bool contextIndependent = true;
	double beam = 1e-20;
	double pbeam = 1e-20;
	double languageWeight = 2.0;
};

class PhoneRecognizer
{
public:
	// Loads the acoustic model and the phone language model (about 0.3 s).
	// NotFound for a missing model folder or phone model.
	static Result<std::unique_ptr<PhoneRecognizer>>
	create(const PhoneRecognizerOptions &options = {});
	~PhoneRecognizer();
	PhoneRecognizer(const PhoneRecognizer &) = delete;
	PhoneRecognizer &operator=(const PhoneRecognizer &) = delete;

	// A new utterance of interleaved S16 audio at `sampleRate` (resampled to
	// the model's 16 kHz mono as it comes).
	Status start(int sampleRate, int channels);
	// More of it: any number of whole sample frames.
	Status feed(std::span<const int16_t> samples);
	// The best phones so far, in the project's phone set, contiguous from 0
	// (silence and pocketsphinx's noise "phones" as sil, runs merged), times
	// from the utterance's first sample, on the model's 10 ms frames.
	std::vector<Label> hypothesis();
	// The utterance's end: its final phones.
	Result<std::vector<Label>> finish();
	// Audio fed since start(), in seconds.
	double seconds() const;

	struct Impl;

private:
	explicit PhoneRecognizer(std::unique_ptr<Impl> impl);
	std::unique_ptr<Impl> impl_;
};

// A whole clip: start, feed, finish.
Result<std::vector<Label>> recognisePhones(PhoneRecognizer &recognizer,
                                           std::span<const int16_t> samples, int sampleRate,
                                           int channels);

} // namespace th
