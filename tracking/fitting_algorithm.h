#pragma once

// A fitting algorithm refines a shape on one pyramid level's image (menpofit's
// split: the model, the fitter that drives the pyramid, and the algorithm are
// separate, so a second algorithm is a new class).

#include <opencv2/core.hpp>

#include "tracking/similarity_transform.h"

namespace th {

struct LevelFit {
	int iterations = 0;
	bool converged = false;
	// RMS of the residual left after projecting out the appearance subspace
	// (grey levels): how well the model explains the image at the fit. A converged
	// fit measures it at its last warp, less than `tolerance` from the final shape,
	// rather than warping once more.
	double residual = 0;
	// Standard deviation of the image warped to the reference frame at the fit
	// (grey levels): the projected-out residual ignores gain, so a blank frame
	// "fits" anywhere, and the tracker checks the contrast it sees.
	double contrast = 0;
};

class FittingAlgorithm
{
public:
	virtual ~FittingAlgorithm() = default;

	virtual const char *name() const = 0;

	// Refine `shape` (this level's pixels) on `grey` (CV_32FC1 at this level) until
	// no landmark moves more than `tolerance` pixels, or `maxIterations`.
	virtual LevelFit fit(const cv::Mat &grey, ShapeVector &shape, int maxIterations,
	                     double tolerance) = 0;

	// The residual at `shape` without moving it.
	virtual double residual(const cv::Mat &grey, const ShapeVector &shape) = 0;
};

} // namespace th
