#pragma once

// Visual speech synthesis (Section 5): phones with durations in, a trajectory
// through face space (b_s, b_a) at the frame rate out.
//
// For each phone: the n codebook examples in the most similar contexts by Eq. (3)
// (synth/unit_selection.h); each example's segment of its take's Hermite curve,
// time-warped linearly to the phone's duration; their average weighted by the
// Eq. (3) scores. The phones' trajectories, concatenated, are sampled at the frame
// rate and a smoothing spline (synth/smoothing_spline.h) is fitted through every
// parameter, "to ensure a smooth transition between synthesis units".

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "platform/error.h"
#include "platform/htk_label.h"
#include "synth/codebook.h"
#include "synth/smoothing_spline.h"
#include "synth/time_warp.h"
#include "synth/unit_selection.h"

namespace th {

struct SynthesisOptions {
	// n of Section 5: examples blended per phone; the paper leaves n open. One
	// example carries its own take's accidents (tracking noise, a blink, its exact
	// timing); a few of the best contexts average those out while they still share
	// the phone's neighbours; many more pull in ever less similar contexts and
	// flatten the movement (the global variance falls). On the fixture corpus
	// (180-take codebook, two held-out sets of 20 takes used for tuning only) the
	// shape RMSE falls from n = 1 to n = 4-5 and is flat after, while the global
	// variance keeps falling: 5.
	int units = 5;
	// C of Eq. (3); 1 (the triphone) in the paper. Wider contexts helped on the
	// fixture corpus (its coarticulation reaches beyond the next phone).
	int context = 1;
	// Cut-off of the smoothing spline, Hz (gain 1/2 there); <= 0: no smoothing.
	// The joins between units are steps, whose energy spreads up to the Nyquist
	// frequency; lip movements of speech lie mostly below it. 4-6 Hz measured
	// best on the fixture corpus (shape RMSE and r), 5 in the middle.
	double smoothingHz = 5.0;
	// Samples of the concatenated units per output frame, taken before the
	// smoothing spline and thinned to the frame rate after it. At one sample a
	// frame a phone shorter than a frame (a /p/ of 30 ms at 25 fps) can fall
	// between two samples and leave no mark on the trajectory at all; sampled
	// finer, every phone enters the spline, which then decides how much of it
	// survives. Ignored without smoothing (the thinned samples would be the
	// frame-rate ones). On the fixture corpus's tuning sets (eval synth
	// --holdout-shift 3 and 6) 4 lowered the shape RMSE a little on both and
	// brought the lips nearer together on /p b m/ (with closureWeight); 4 puts a
	// sample every 10 ms at 25 fps.
	int samplesPerFrame = 4;
	// Weight, in the smoothing spline, of the samples inside /p b m/ (the others
	// weigh one): the lips must meet on a bilabial, and a spline that weighs every
	// sample alike rounds the closure off into a half-open mouth: on the fixture
	// corpus at weight 1 the lips close on a third of the held-out bilabials, the
	// ground truth on all. On the tuning sets (as above) closure rose with the
	// weight, and 10 is the largest at which the shape RMSE stayed within 0.001 of
	// its best on both sets (closed on 92% and 85% of their bilabials).
	double closureWeight = 10.0;
	// Output frame rate; <= 0: the codebook's (the corpus's).
	double fps = 0;
};

// A phone as synthesised: what was asked and which examples made it.
struct SynthesisedPhone {
	TargetPhone target;
	Phone source = Phone::Sil; // whose examples were used (target.phone unless it had none)
	FrameRange frames;         // the output frames it covers
	uint32_t firstUnit = 0;    // its choices: Synthesis::units[firstUnit, +unitCount)
	uint32_t unitCount = 0;
};

struct Synthesis {
	double fps = 0;
	int shapeParams = 0;       // t_s: the first columns of params
	int appearanceParams = 0;  // t_a: the rest
	std::vector<double> times; // frame f at f / fps seconds
	Eigen::MatrixXd params;    // frames x (t_s + t_a)
	std::vector<SynthesisedPhone> phones;
	std::vector<UnitChoice> units;

	size_t frames() const { return times.size(); }
	double duration() const { return phones.empty() ? 0 : phones.back().target.end; }
	auto shape() const { return params.leftCols(shapeParams); }
	auto appearance() const { return params.rightCols(appearanceParams); }
};

class Synthesiser
{
public:
	// Errors (InvalidArgument): a codebook without segments or frame rate, units
	// < 1, a context width outside [0, 16], samples per frame outside [1, 16], a
	// non-finite option.
	static Result<Synthesiser> create(const Codebook &codebook,
	                                  const SynthesisOptions &options = {});

	const Codebook &codebook() const { return selector_.codebook(); }
	const SynthesisOptions &options() const { return options_; }
	double fps() const { return fps_; }
	const UnitSelector &selector() const { return selector_; }

	// Phones (HTK labels, ARPAbet + sil; see targetPhones() for the checks) to
	// parameters. The output has `frameCount` frames, or (0) as many as the
	// utterance needs (framesFor(last end, fps)); frames after the last phone
	// hold its end. Reuses the storage of `out` and of this synthesiser: in a
	// steady state (utterances no longer than before) the only allocations are
	// the per-utterance phone list, none per frame. Not for two threads at once.
	Status synthesise(std::span<const Label> phones, Synthesis &out, int64_t frameCount = 0);
	Result<Synthesis> synthesise(std::span<const Label> phones, int64_t frameCount = 0);

private:
	Synthesiser(UnitSelector selector, const SynthesisOptions &options, double fps);

	UnitSelector selector_;
	SynthesisOptions options_;
	double fps_;
	SmoothingSpline spline_;
	std::vector<TargetPhone> targets_;
	std::vector<UnitChoice> choices_;
	std::vector<double> sample_;
	Synthesis fine_;              // the concatenation sampled samplesPerFrame times a frame
	std::vector<double> weights_; // the spline's, per sample
};

// The common start of every synthesis (the synthesiser's and the baselines'):
// checks and completes the labels (targetPhones()) into `targets`, and sizes `out`
// for `frameCount` frames (0: as many as the utterance needs) at `fps`, with one
// SynthesisedPhone per target (its frames; the last phone holds to the end) and
// no units yet. `fps` must be positive.
Status beginSynthesis(const Codebook &codebook, std::span<const Label> labels, double fps,
                      int64_t frameCount, std::vector<TargetPhone> &targets, Synthesis &out);

// The second half of beginSynthesis: `out` sized for `frames` frames at `fps`
// (positive) with one SynthesisedPhone per target. Reuses the storage of `out`.
void layoutSynthesis(const Codebook &codebook, std::span<const TargetPhone> targets, double fps,
                     int64_t frames, Synthesis &out);

// Samples `phones`' blended examples at the frames of `out` (already sized:
// out.times and out.params rows), one phone's frames from its choices: the
// warp, blend and concatenation of Section 5 without the smoothing. Shared by the
// synthesiser and the single-unit baseline. `sample` is scratch (dims doubles).
void renderUnits(const Codebook &codebook, Synthesis &out, std::vector<double> &sample);

// One example of `renderUnits`: unit `unit`'s segment warped onto `target`'s
// interval, sampled at `times` (a time past the target's end takes its end) and
// added, times its weight, to the matching rows of `rows` (one a time, the
// codebook's dims as columns). Shared with the incremental synthesiser, whose
// samples lie in a window rather than from the utterance's start. `sample` is
// scratch.
void addWarpedUnit(const Codebook &codebook, const TargetPhone &target, const UnitChoice &unit,
                   std::span<const double> times, Eigen::Ref<Eigen::MatrixXd> rows,
                   std::vector<double> &sample);

} // namespace th
