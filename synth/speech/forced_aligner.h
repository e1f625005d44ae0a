#pragma once

// Forced alignment of a recorded sentence to phones: the role HTK plays in the
// paper (Section 4.1), here with pocketsphinx 5prealpha and its en-us acoustic
// model. That version has no public phone aligner, so the transcript is spelt
// as a JSGF grammar of one-phone "words" (p_dh p_ah ...), each word's
// pronunciations as alternatives and an optional, costly silence between
// words, and the decoder's best path through that grammar gives the phone
// times.
//
// pocketsphinx logs a great deal to stderr; here its messages go to the
// Pocketsphinx log category at Debug level (talkinghead -vv shows them).

#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"
#include "platform/htk_label.h"
#include "platform/wav.h"
#include "synth/speech/cmu_dict.h"
#include "synth/speech/phone_set.h"

namespace th {

// Where Debian's pocketsphinx-en-us puts the acoustic model.
inline constexpr std::string_view kPocketsphinxModelDir =
        "/usr/share/pocketsphinx/model/en-us/en-us";

struct ForcedAlignerOptions {
	fs::path modelDir{ kPocketsphinxModelDir };
	fs::path dictionary{ kCmuDictPath }; // CMU-format pronunciations
	// Decoder beams. pocketsphinx's defaults (1e-48) lose the grammar's only
	// path on most sentences ("final result does not match the grammar");
	// 1e-80 still failed on 1 sentence of 12, 1e-120 on none.
	double beam = 1e-120;
	double pbeam = 1e-120;
	double wbeam = 1e-100;
	// Added to every inner phone boundary the decoder reports (milliseconds).
	// A segment "starts" at the first 10 ms frame it owns, but that frame's
	// 25.6 ms analysis window is centred 12.8 ms later, so the decoder's
	// boundaries come out early. Measured on fixture sentences 101-160 (not
	// the 1-60 the accuracy was first reported on; the 200-take evaluation
	// corpus of docs/evaluation.md includes them): mean absolute error 20.6 ms
	// unshifted, 17.2 at 7.8 ms (the frame-centre midpoint), 16.9 at 10 and
	// 12 ms, 17.2 at 15 ms; one frame it is (measured with free pauses).
	double boundaryShiftMs = 10.0;
	// Offer espeak-ng's pronunciation of every word besides the dictionary's.
	// For words the dictionary lacks it is the only one either way; as an
	// extra alternative it changed nothing measurable on the fixture corpus.
	bool espeakAlternatives = false;
	// What a pause between two words costs the path, in nats of acoustic
	// log-likelihood: the grammar's silence branch has weight exp(-penalty)
	// against 1 for going straight on. Free pauses (0) let the decoder call
	// a stop's closure, or the silent gap before a weak fricative, a pause:
	// 458 inner pauses on the 200-take fixture corpus against 2 in its
	// labels (44 at 100 nats), so the codebook learned "sil" inside words
	// that espeak-ng's phone times, which synthesis runs on, never have. On
	// fixture sentences 301-360 (not the 1-200 the results are reported
	// on), 0 gave 128 inner pauses against none in the labels, 27.6 nats (a weight
	// of 1e-12) 83, 69 nats 27 and 100 nats 7, with the mean boundary error
	// 15.4, 15.4, 15.3 and 15.2 ms. A real pause of a few hundred ms is
	// silence over tens of frames, worth far more than 100 nats, and stays.
	// At most 100: sphinxbase keeps the weight as a float, and exp(-100)
	// is already a subnormal one (the least is 1.4e-45, about 103 nats).
	double pausePenaltyNats = 100.0;
	std::string espeakVoice = "en-us";
};

// The pronunciations the aligner allows for one transcript word.
struct WordPronunciations {
	std::string word;
	std::vector<Pronunciation> alternatives; // at least one, no duplicates
};

class EspeakTts;

class ForcedAligner
{
public:
	// Reads the dictionary and starts espeak-ng; the pocketsphinx decoder is
	// made (about 0.2 s) on the first align(). Errors: NotFound for a missing
	// model folder or dictionary, Corrupt for a bad dictionary, InvalidArgument
	// for a beam outside (0, 1), a shift beyond +-100 ms or a pause penalty
	// outside [0, 100].
	static Result<std::unique_ptr<ForcedAligner>>
	create(const ForcedAlignerOptions &options = {});
	~ForcedAligner();

	ForcedAligner(const ForcedAligner &) = delete;
	ForcedAligner &operator=(const ForcedAligner &) = delete;

	const ForcedAlignerOptions &options() const { return options_; }

	// The transcript's words (lower case, punctuation other than inner
	// apostrophes dropped) and the pronunciations the grammar allows for each:
	// the dictionary's, or espeak-ng's for a word the dictionary lacks (or as
	// a further alternative with espeakAlternatives). InvalidArgument for a
	// transcript without words or a word neither source can pronounce.
	Result<std::vector<WordPronunciations>> pronunciations(const std::string &transcript);

	// Align `transcript` to interleaved S16 audio at any rate and channel count
	// (resampled to 16 kHz mono first). The labels are contiguous, start at 0,
	// end at the end of the audio (rounded up to a whole HTK unit), name phones
	// in the project's set with silence as "sil" (one label per pause), and
	// follow one of the allowed pronunciations of every word in order. A take
	// with no path at options().pausePenaltyNats is decoded again with free
	// pauses before it is given up.
	// Errors: InvalidArgument for no audio (or under 0.1 s), a bad rate or
	// channel count, or an unusable transcript; NotFound/Corrupt when the
	// model cannot be loaded; Internal when the decoder finds no path through
	// the grammar (name the take in the caller: withContext()).
	//
	// Safe to call from several threads at once: each concurrent call takes a
	// decoder of its own from a pool (made on first need and kept).
	Result<std::vector<Label>> align(std::span<const int16_t> samples, int sampleRate,
	                                 int channels, const std::string &transcript);
	Result<std::vector<Label>> align(const AudioClip &clip, const std::string &transcript);

private:
	class Decoder;

	ForcedAligner(const ForcedAlignerOptions &options, CmuDict dict,
	              std::unique_ptr<EspeakTts> tts);

	Result<std::unique_ptr<Decoder>> takeDecoder();
	void returnDecoder(std::unique_ptr<Decoder> decoder);

	ForcedAlignerOptions options_;
	CmuDict dict_;
	std::unique_ptr<EspeakTts> tts_;
	std::mutex poolMutex_;
	std::vector<std::unique_ptr<Decoder>> pool_; // idle decoders
};

// The JSGF grammar align() decodes with: optional silence at both ends and,
// at a cost of `pausePenaltyNats` (see ForcedAlignerOptions), between words;
// each word a choice among its pronunciations spelt as phone words
// ("p_dh p_ah"). Exposed for tests and for inspecting failures.
std::string alignmentGrammar(std::span<const WordPronunciations> words, double pausePenaltyNats);

// Resample interleaved S16 audio to mono at `outRate` with libswresample
// (channels are averaged). InvalidArgument for a bad rate or channel count.
Result<std::vector<int16_t>> resampleToMono(std::span<const int16_t> samples, int sampleRate,
                                            int channels, int outRate);

} // namespace th
