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

// One system averaged over the held-out takes (NaN where no take has a value).
// RMSE and DTW are in standard deviations of each parameter over the codebook.
struct SystemFigures {
	double shapeRmse = 0, shapeR = 0, shapeGvRatio = 0, shapeDtw = 0;
	double appearanceRmse = 0, appearanceR = 0, appearanceGvRatio = 0, appearanceDtw = 0;
	double landmarkRmsePx = 0;
	double allShapeRmse = 0, allShapeR = 0; // over every shape parameter
	// Over the shape modes that move mostly the mouth and jaw (NaN without them).
	double mouthShapeRmse = 0, mouthShapeR = 0;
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

struct SynthesisEvaluation {
	std::vector<std::string> heldOut;
	size_t codebookTakes = 0, codebookSegments = 0;
	double codebookBuildSeconds = 0;
	double fps = 0;
	int shapeParamsAveraged = 0, appearanceParamsAveraged = 0;
	std::vector<ShapeModeRegion> shapeModes; // iBUG 68 markup only
	std::vector<int> mouthShapeModes;
	SystemFigures synth, phoneMean, singleUnit;
	std::vector<HeldOutTake> perTake; // in corpus order
	double synthesisSeconds = 0, realtimeFactor = 0;
	cv::Mat figure; // Figure 1 of the paper, when asked for
};

// The held-out takes: K spread evenly over the corpus's N, the middle of each
// of K equal runs (deterministic, and not all from one end of the recording),
// moved on by `shift` takes.
std::vector<size_t> heldOutIndices(size_t n, size_t k, size_t shift);

// Builds the codebook without the held-out takes, synthesises every held-out
// take from its own phone labels and compares it, and the baselines, with the
// take's tracked trajectory. Errors name the take or file at fault; a holdout
// that leaves no takes for the codebook, or a plot take not held out, is an
// InvalidArgument.
Result<SynthesisEvaluation> evaluateSynthesis(const Corpus &corpus, const FaceModel &model,
                                              const SynthesisEvaluationOptions &options);

} // namespace th
