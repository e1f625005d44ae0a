#pragma once

// Synthesis (Section 5) against the original trajectories of takes the codebook
// has not seen, with two baselines: the context-free phone mean and the single
// best unit of Eq. (3) without blending or smoothing.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "capture/corpus.h"
#include "platform/error.h"
#include "synth/codebook.h"
#include "synth/synthesiser.h"
#include "tracking/face_model.h"

namespace th {

struct SynthesisEvaluationOptions {
	int holdout = 20;     // takes held out of the codebook
	int holdoutShift = 0; // moves the held-out takes on (another test set)
	SynthesisOptions synthesis;
	CodebookOptions codebook;
	bool plot = false;    // draw Figure 1 for `plotTake`
	std::string plotTake; // empty: the first held out
};

// One system on one take, averaged over the leading parameters.
struct TakeFigures {
	double shapeRmse = 0, shapeR = 0, appearanceRmse = 0, appearanceR = 0;
	double landmarkRmsePx = 0;
};

// How far the lips close on /p b m/ (synth/lip_closure.h), over every bilabial of
// the held-out takes' labels; iBUG 68 markup only (NaN and 0 phones otherwise).
struct LipClosureFigures {
	size_t phones = 0;      // bilabials with a value
	double minimumPx = 0;   // mean over them of the smallest aperture, pixels
	double closedShare = 0; // share whose smallest aperture is below closedBelowPx
};

// One system averaged over the held-out takes (NaN where no take has a value).
// RMSE and DTW are in standard deviations of each parameter over the codebook.
struct SystemFigures {
	double shapeRmse = 0, shapeR = 0, shapeGvRatio = 0, shapeDtw = 0;
	double appearanceRmse = 0, appearanceR = 0, appearanceGvRatio = 0, appearanceDtw = 0;
	double landmarkRmsePx = 0;
	double allShapeRmse = 0, allShapeR = 0; // over every shape parameter
	// Over the shape modes that move mostly the mouth and jaw (NaN without them).
	double mouthShapeRmse = 0, mouthShapeR = 0;
	LipClosureFigures bilabial;
	// Per leading parameter.
	std::vector<double> shapeRmsePer, shapeRPer, shapeGvRatioPer;
	std::vector<double> appearanceRmsePer, appearanceRPer, appearanceGvRatioPer;
};

struct HeldOutTake {
	std::string id;
	size_t frames = 0;
	TakeFigures synth, phoneMean, singleUnit;
};

// Where a shape mode moves the face: the share of its unit eigenvector on each region.
struct ShapeModeRegion {
	int mode = 0;
	double jawMouth = 0, eyes = 0, browsNose = 0;
};

// The synthesiser with one of its steps changed, scored like it: what that step
// adds (single unit with the same smoothing: the blending; without smoothing: the
// spline; at another sampling: sampling the joined units finer than the frames;
// with equal weights: the spline's closure weight on /p b m/).
struct SynthesisVariant {
	// single_unit_smoothed, unsmoothed, frame_rate_sampling (or fine_sampling when
	// the synthesiser samples once a frame), equal_weights
	std::string name;
	SynthesisOptions options;
	SystemFigures figures;
};

struct SynthesisEvaluation {
	std::vector<std::string> heldOut;
	size_t codebookTakes = 0, codebookSegments = 0;
	double codebookBuildSeconds = 0;
	double fps = 0;
	int shapeParamsAveraged = 0, appearanceParamsAveraged = 0;
	std::vector<ShapeModeRegion> shapeModes; // iBUG 68 markup only
	std::vector<int> mouthShapeModes;
	SystemFigures synth, phoneMean, singleUnit;
	std::vector<SynthesisVariant> variants;
	// The lips of the same bilabials in the fixture's ground truth (landmarks.csv,
	// scaled to the synthesis's pose by a similarity onto the model's mean shape;
	// 0 phones without it) and in the take's tracked trajectory through the model.
	LipClosureFigures truthBilabial, trackedBilabial;
	// "Closed": below a tenth of the talker's mean aperture over the held-out
	// frames (in the ground truth, or the tracked trajectory without it).
	double closedBelowPx = 0;
	std::vector<HeldOutTake> perTake; // in corpus order
	double synthesisSeconds = 0, realtimeFactor = 0;
	cv::Mat figure; // Figure 1 of the paper, when asked for
};

// The held-out takes: K spread evenly over the corpus's N, the middle of each
// of K equal runs (deterministic, and not all from one end of the recording),
// moved on by `shift` takes.
std::vector<size_t> heldOutIndices(size_t n, size_t k, size_t shift);

// A take's tracked trajectory (its `options.paramsName`) at `times` (frame f at
// f / fps on the take's audio clock), one row each, through the same curve the
// codebook fits to it: what a synthesis of the take is compared with. NotFound
// when no frame is confident enough.
Result<Eigen::MatrixXd> trackedTrajectoryAt(const Corpus &corpus, const std::string &id,
                                            const CodebookOptions &options, const FaceModel &model,
                                            const std::vector<double> &times);

// The takes of `corpus` held out (heldOutIndices) and the rest, in corpus
// order. InvalidArgument for a holdout that leaves no takes for the codebook.
struct HeldOutSplit {
	std::vector<std::string> heldOut, training;
};
Result<HeldOutSplit> splitHeldOut(const Corpus &corpus, int holdout, int shift);

// Builds the codebook without the held-out takes, synthesises every held-out
// take from its own phone labels and compares it, and the baselines, with the
// take's tracked trajectory. Errors name the take or file at fault; a holdout
// that leaves no takes for the codebook, or a plot take not held out, is an
// InvalidArgument.
Result<SynthesisEvaluation> evaluateSynthesis(const Corpus &corpus, const FaceModel &model,
                                              const SynthesisEvaluationOptions &options);

} // namespace th
