#pragma once

// Project-out inverse compositional fitting under a Gaussian prior on the shape
// parameters: the maximum a posteriori fit instead of the least-squares one
// inside a box (the MAP formulation of AAM fitting with a shape prior; cf.
// Papandreou and Maragos, "Adaptive and constrained algorithms for inverse
// compositional active appearance model fitting", CVPR 2008). Each iteration
// minimises
//
//   |e_po - SD_po Δp|² + λ Σ_i (b_i + Δb_i)² / σ_i²,
//
// the projected-out error of project-out plus the shape prior at the shape
// after the step, with Δb the change of b_s that the step's inverse
// composition makes, to first order (Δb = -T Δp / L: the .cpp).
// Thirty training frames size a rarely made movement's mode badly; a box of
// ±k σ either cuts such a movement short or, wide enough for it, lets the
// modes the frames barely show wander. The prior lets the image pull a shape
// parameter as far as the evidence for it outweighs its cost, and so lets the
// fitter keep modes a box would have to drop.
//
// λ = weight × residualScale², the level's residual variance on an unseen face
// (FitLevel::residualScale): weight 1 would be the posterior of independent
// pixel noise; neighbouring pixels are far from independent, so the weight
// that fits best is much larger (docs/tracking.md).
//
// The Hessian stays constant, so an iteration costs what project-out's does
// plus a (parameters × shape modes) product.

#include <Eigen/Core>

#include "tracking/project_out_ic.h"

namespace th {

// The prior's weight chosen on FGNET's five development splits inside frames
// 0-499, forward and backward in time (docs/tracking.md).
inline constexpr double kShapePriorWeight = 40.0;

class MapProjectOutInverseCompositional : public ProjectOutInverseCompositional
{
public:
	// Borrows `shape` and `level`, which must outlive the algorithm. The prior
	// is over `shape`'s modes, with their variances; its limits() still bound
	// each parameter. `weight` >= 0; at 0 (or on a level without a residual
	// scale) this is project-out on `shape`.
	MapProjectOutInverseCompositional(const ShapeModel &shape, const FitLevel &level,
	                                  double weight = kShapePriorWeight);

	const char *name() const override
	{
		return "maximum a posteriori project-out inverse compositional";
	}
	LevelFit fit(const cv::Mat &grey, ShapeVector &shape, int maxIterations,
	             double tolerance) override;

	double weight() const { return weight_; }

protected:
	bool step(Eigen::VectorXd &dp) override;

private:
	double weight_ = 0;
	// Δp = H_map^-1 SD_po^T e + prior_ b_s, prior_ = H_map^-1 T^T D L: the
	// prior's pull towards the mean shape at the current parameters,
	// (4 + t_s) x t_s.
	Eigen::MatrixXd prior_;
};

} // namespace th
