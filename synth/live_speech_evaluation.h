#pragma once

// The speech-driven avatar measured offline (`talkinghead eval live-speech`):
// on takes held out of the codebook, each take's audio goes to the streaming
// phone recogniser in blocks, as a microphone would deliver it; the partial
// hypotheses drive the incremental synthesiser at each lag; the frames it
// emits are compared with the take's tracked trajectory, as `eval synth`
// compares its synthesis. Beside it, on the same takes:
//
// - offline synthesis from the take's labels (the aligned transcript): the
//   upper bound, a recogniser that makes no mistakes and a lag without end;
// - offline synthesis from the recogniser's final phones: what the lag could
//   reach with this recogniser;
// - the phone-mean baseline on the recogniser's final phones: context-free.
//
// And the recogniser itself against the takes' true phones: phone error rate
// and boundary error.

#include <string>
#include <vector>

#include "capture/corpus.h"
#include "platform/error.h"
#include "synth/codebook.h"
#include "synth/incremental_synthesiser.h"
#include "synth/speech/alignment_error.h"
#include "synth/speech/phone_recognizer.h"
#include "synth/speech/speaker_adaptation.h"
#include "synth/synthesiser.h"
#include "tracking/face_model.h"

namespace th {

struct LiveSpeechEvaluationOptions {
	int holdout = 20; // as eval synth: the same held-out takes
	int holdoutShift = 0;
	SynthesisOptions synthesis;
	CodebookOptions codebook;             // labelsName: the labels the codebook is built from
	std::string truthName = "phones.lab"; // the true phones, for the recogniser's figures
	PhoneRecognizerOptions recognizer;
	// Adapt the recogniser's acoustic model to the codebook's takes first
	// (speaker_adaptation.h, with the codebook's labels), so that the
	// held-out takes are never heard by it. `adaptation.baseModel` is the
	// model adapted (the command line makes it --acoustic-model);
	// recognizer.modelDir is then ignored.
	bool adaptRecogniser = false;
	SpeakerAdaptationOptions adaptation;
	std::vector<int> lagsMs = { 100, 250, 500 };
	int blockMs = 10; // audio fed at a time
	double historySeconds = IncrementalSynthesisOptions{}.historySeconds;
};

// One system over the held-out takes: the per-take means over the leading
// shape parameters, averaged over the takes. RMSE in standard deviations of
// each parameter over the codebook.
struct LiveSpeechFigures {
	std::string name;
	int lagMs = -1; // the incremental ones
	double shapeRmse = 0, shapeR = 0;
	double appearanceRmse = 0, appearanceR = 0;
	// The incremental ones: phones chosen again in the look-ahead, per update.
	double reselectionsPerSecond = 0;
};

struct LiveSpeechEvaluation {
	std::vector<std::string> heldOut;
	size_t codebookTakes = 0;
	size_t adaptationTakes = 0; // with adaptRecogniser: the takes bw aligned
	double adaptationSeconds = 0;
	double fps = 0;
	int shapeParamsAveraged = 0;
	// The recogniser on the held-out takes.
	int truthPhones = 0, edits = 0, matchedPhones = 0;
	double phoneErrorRate() const
	{
		return truthPhones ? static_cast<double>(edits) / truthPhones : 0;
	}
	BoundaryStats boundaries;
	double audioSeconds = 0, recogniserSeconds = 0, synthesisSeconds = 0;
	LiveSpeechFigures offline, offlineRecognised, phoneMeanRecognised;
	std::vector<LiveSpeechFigures> incremental; // one per lag, in the order asked
};

// Errors name the take or file at fault; no lags, a lag below 0, or a holdout
// that leaves no takes for the codebook are InvalidArgument.
Result<LiveSpeechEvaluation> evaluateLiveSpeech(const Corpus &corpus, const FaceModel &model,
                                                const LiveSpeechEvaluationOptions &options,
                                                const TakeProgress &progress);

} // namespace th
