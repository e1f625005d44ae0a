#pragma once

// Visual speech synthesis as the phones are heard: the synthesiser of Section 5
// (synth/synthesiser.h) made incremental, for an avatar driven by a phone
// recogniser on live audio.
//
// The phones come as the recogniser's partial hypothesis: contiguous from the
// utterance's start up to the audio heard so far, and liable to change near
// its end. Frames are emitted `lag` behind the audio: frame f (at f / fps) once
// the audio reaches f / fps + lag. That look-ahead is the window in which the
// synthesis may still change its mind:
//
// - a phone that ends at or before the newest emitted frame is decided for
//   good: its identity, its interval and its examples are frozen, and later
//   hypotheses that revise it are ignored;
// - every phone after it is re-selected by Eq. (3) on each update, its left
//   context from the frozen phones, its right context from the hypothesis
//   (sil beyond the hypothesis's end, as beyond an utterance's end);
// - the emitted frames come from the blended examples over a window of the
//   last `historySeconds` before them and everything heard after them, sampled
//   as the offline synthesiser samples and smoothed by the same smoothing
//   spline over that window: an emitted frame is never revised.
//
// With the whole utterance's labels given at every update and a lag past the
// spline's reach, the frames are the offline synthesiser's (to the spline's
// window edges); with labels known only up to the audio, the right context of
// the phones near the newest audio is what the lag buys.

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "platform/error.h"
#include "platform/htk_label.h"
#include "synth/codebook.h"
#include "synth/smoothing_spline.h"
#include "synth/synthesiser.h"
#include "synth/unit_selection.h"

namespace th {

struct IncrementalSynthesisOptions {
	SynthesisOptions synthesis;
	// Frames are emitted this long behind the audio. Chosen with `eval
	// live-speech` on the fixture's tuning split (200 takes, seed 7, the
	// held-out takes moved on by 3; never the reported split): shape r 0.198
	// at 0 ms, 0.474 at 100, 0.507 at 150, 0.521 at 200, 0.522 at 250, 0.523
	// at 350, 0.524 at 500. 200 ms is the shortest lag within 0.01 of the
	// best: the right context and the recogniser's second thoughts are in by
	// then.
	double lagSeconds = 0.2;
	// The blended examples before the first frame to emit that the smoothing
	// spline still sees. The spline (5 Hz at 100 samples a second) forgets a
	// sample's influence by a factor e about every 45 ms, so 0.5 s leaves the
	// frames as the whole utterance's spline would make them, to about 1e-5
	// of the signal.
	double historySeconds = 0.5;
};

// Counts that say how much the look-ahead was used.
struct IncrementalSynthesisStats {
	uint64_t updates = 0;
	uint64_t framesEmitted = 0;
	uint64_t phonesFrozen = 0;
	// Selections of a phone in the look-ahead that differed from its previous
	// selection (another phone, other examples or weights).
	uint64_t reselections = 0;
};

class IncrementalSynthesiser
{
public:
	// Errors: as Synthesiser::create, and a lag or history that is negative
	// or not finite (InvalidArgument).
	static Result<IncrementalSynthesiser> create(const Codebook &codebook,
	                                             const IncrementalSynthesisOptions &options);

	const IncrementalSynthesisOptions &options() const { return options_; }
	double fps() const { return fps_; }
	int dims() const { return static_cast<int>(codebook_.dims()); }
	const IncrementalSynthesisStats &stats() const { return stats_; }

	// A new utterance: nothing heard, nothing emitted.
	void reset();

	// The hypothesis after `heardSeconds` of audio (labels as the recogniser
	// gives them: ARPAbet and sil, in order, not overlapping; a gap is sil).
	// Emits every frame at or before heardSeconds - lag not emitted yet; they
	// are the rows of emitted() until the next call. Errors
	// (InvalidArgument): a phone outside the phone set, heardSeconds going
	// backwards or not finite.
	Status update(std::span<const Label> hypothesis, double heardSeconds);
	// The utterance ended after `heardSeconds`: the final phones, and every
	// frame up to its end (those before heardSeconds).
	Status finish(std::span<const Label> phones, double heardSeconds);

	// The frames the last update emitted: emittedCount() of them, the first
	// frame firstEmitted() of the utterance; each t_s + t_a parameters.
	int64_t emittedCount() const { return emittedCount_; }
	int64_t firstEmitted() const { return firstEmitted_; }
	std::span<const double> emittedFrame(int64_t i) const
	{
		return { emitted_.data() + i * emitted_.cols(),
			 static_cast<size_t>(emitted_.cols()) };
	}
	// Frames emitted since reset().
	int64_t framesEmitted() const { return nextFrame_; }
	// The audio heard (seconds) at which the next frame is due.
	double nextDueSeconds() const
	{
		return static_cast<double>(nextFrame_) / fps_ + options_.lagSeconds;
	}
	// The same in sample frames at `sampleRate`: feeding the recogniser up to
	// exactly there (not to the end of whatever block holds it) makes the
	// frames depend on the audio alone, not on how it was cut into blocks.
	int64_t nextDueSample(int sampleRate) const
	{
		return static_cast<int64_t>(std::ceil(nextDueSeconds() * sampleRate - 1e-6));
	}

	// The phones decided so far (the frozen ones still remembered; the oldest
	// are forgotten once no window or context needs them), then the ones in
	// the look-ahead, as the last update planned them.
	struct PlannedPhone {
		TargetPhone target;
		Phone source = Phone::Sil; // whose examples (the phone, or its stand-in)
		std::vector<UnitChoice> units;
		bool frozen = false;
	};
	const std::vector<PlannedPhone> &plan() const { return plan_; }

private:
	IncrementalSynthesiser(const Codebook &codebook, UnitSelector selector,
	                       const IncrementalSynthesisOptions &options, double fps);
	Status advance(std::span<const Label> hypothesis, double heardSeconds, bool final);
	Status planFrom(std::span<const Label> hypothesis, double heardSeconds, bool final);
	void emitUpTo(int64_t lastFrame);

	const Codebook &codebook_;
	UnitSelector selector_;
	IncrementalSynthesisOptions options_;
	double fps_;
	int samplesPerFrame_;
	IncrementalSynthesisStats stats_;

	double heard_ = 0;
	int64_t nextFrame_ = 0;                       // the first frame not emitted yet
	int64_t firstEmitted_ = 0, emittedCount_ = 0; // of emitted_
	std::vector<PlannedPhone> plan_, previous_;   // frozen first
	size_t frozen_ = 0;                           // how many of plan_ are frozen
	std::vector<TargetPhone> targets_;
	std::array<double, kPhoneCount> meanDuration_{}; // over the codebook's examples
	std::vector<double> sample_, times_, weights_;
	// Capacity; the rows in use are a prefix. Row-major output: a frame's
	// parameters are contiguous.
	Eigen::MatrixXd window_;
	Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> emitted_;
	SmoothingSpline spline_;
};

} // namespace th
