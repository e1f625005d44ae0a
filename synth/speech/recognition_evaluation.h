#pragma once

// The streaming phone recogniser against a corpus's ground-truth labels
// (`talkinghead eval phones`): every take's audio fed in blocks as a
// microphone would deliver it, the final phones compared with the take's
// label file (phone error rate, boundary error of the phones it got right),
// and the partial hypotheses compared with the final one at a range of lags:
// how far behind the newest audio the recogniser stops changing its mind, the
// price in delay of a speech-driven avatar.

#include <map>
#include <span>
#include <string>
#include <vector>

#include "capture/corpus.h"
#include "capture/take_list.h"
#include "platform/error.h"
#include "synth/speech/alignment_error.h"
#include "synth/speech/forced_aligner.h"
#include "synth/speech/phone_recognizer.h"

namespace th {

struct RecognitionOptions {
	PhoneRecognizerOptions recognizer;
	int blockMs = 10;                                        // audio fed at a time
	std::vector<int> lagsMs = { 0, 50, 100, 150, 250, 500 }; // stability measured at these
};

struct RecognitionEvaluation {
	size_t takes = 0;
	int truthPhones = 0; // non-silence phones of the truth
	int recognisedPhones = 0;
	int edits = 0; // substitutions + insertions + deletions
	double phoneErrorRate() const
	{
		return truthPhones ? static_cast<double>(edits) / truthPhones : 0;
	}
	int matchedPhones = 0;
	BoundaryStats boundaries; // of the matched phones
	double audioSeconds = 0;
	double decodeSeconds = 0; // wall time feeding, decoding and asking for hypotheses
	// Lag (ms) -> the share of the audio's 10 ms frames that the partial
	// hypothesis, that long after the frame was fed, already labels with the
	// final hypothesis's phone.
	std::map<int, double> stability;
	// evaluateRecognitionOfRecordings: the recordings set aside, each with
	// why (its transcript could not be aligned).
	std::vector<std::string> skipped;
};

// Every take of `corpus` with `truthName` labels and audio. Errors: a corpus
// without such takes, a label or audio file that cannot be read (naming it),
// a recogniser that cannot be made.
Result<RecognitionEvaluation> evaluateRecognition(const Corpus &corpus,
                                                  const std::string &truthName,
                                                  const RecognitionOptions &options,
                                                  const TakeProgress &progress);

// Recordings that are not takes (`eval phones --list`: a WAV and what is said
// in it, as `corpus add --list` reads them): real speech, whose true phones
// are its transcript force-aligned to its audio (as `align` labels a take),
// for there are no others. A recording that cannot be aligned is set aside,
// named in `skipped`; an unreadable one is an error naming it, and so is a
// list of which none could be aligned.
Result<RecognitionEvaluation>
evaluateRecognitionOfRecordings(std::span<const TakeListEntry> recordings,
                                const ForcedAlignerOptions &aligner,
                                const RecognitionOptions &options, const TakeProgress &progress);

} // namespace th
