#pragma once

// The fitter's features: what the fitting algorithms see of a frame at each
// pyramid level, and what the fitter's appearance models are trained on (the
// RGB appearance model of encoding and synthesis is not affected). Grey levels
// (one channel) are the paper's; image gradient orientations (two channels)
// are Tzimiropoulos, Alabort-i-Medina, Zafeiriou and Pantic's IGO features
// ("Generic active appearance models revisited", ACCV 2012), which leave out
// how bright an edge is and keep which way it runs.

#include <string>

#include <opencv2/core.hpp>

#include "platform/error.h"

namespace th {

enum class FitFeatureKind { Grey, GradientOrientations };

struct FitFeatures {
	FitFeatureKind kind = FitFeatureKind::Grey;
	// Gradient orientations: g / sqrt(|g|^2 + epsilon^2), so that flat regions
	// stay near zero instead of turning sensor noise into unit vectors (grey
	// levels per pixel). 10 was chosen on FGNET's development splits
	// (docs/tracking.md).
	float epsilon = 10;

	int channels() const { return kind == FitFeatureKind::Grey ? 1 : 2; }
	// "grey" or "igo".
	const char *name() const;
};

// The kind a name ("grey", "igo") stands for; InvalidArgument naming the
// choices otherwise.
Result<FitFeatureKind> fitFeatureKind(const std::string &name);

// Computes features of grey-level images into buffers it reuses: nothing is
// allocated per frame once the image size is steady.
class FitFeatureExtractor
{
public:
	// `grey` (CV_32FC1) as `features` say: `grey` itself for grey levels, else
	// a buffer of this extractor's (valid until the next call).
	const cv::Mat &compute(const FitFeatures &features, const cv::Mat &grey);

private:
	cv::Mat out_, gx_, gy_;
};

} // namespace th
