#pragma once

// Project-out inverse compositional fitting with a robust error norm, made
// efficient by spatial coherence (Baker, Gross and Matthews, "Lucas-Kanade 20
// Years On", Part 2: robust error functions with the Hessian kept constant
// over each region). Pixels the model cannot explain (teeth in a laugh, closed
// eyes, a hand) come in patches; each triangle of the reference mesh gets one
// weight from its projected-out residual, Huber's: 1 while the triangle's RMS
// residual is within k times the model's own residual on an unseen face, k
// over it beyond. The Gauss-Newton Hessian is then the weighted sum of
// per-triangle Hessians computed once, so an iteration costs the project-out
// step plus a (params x params) sum over the triangles and a small solve.

#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "tracking/project_out_ic.h"

namespace th {

struct RobustFitOptions {
	// k: a triangle weighs one while its RMS residual is within k times the
	// level's residualScale (the residual the model leaves on a face it was not
	// trained on), k / (RMS / residualScale) beyond.
	double huberK = 2.0;
};

class RobustProjectOutInverseCompositional : public ProjectOutInverseCompositional
{
public:
	// Borrows `shape` and `level`, which must outlive the algorithm.
	RobustProjectOutInverseCompositional(const ShapeModel &shape, const FitLevel &level,
	                                     const RobustFitOptions &options = {});

	const char *name() const override { return "robust project-out inverse compositional"; }

	// The weights of the last iteration, one per triangle (for tests).
	const std::vector<double> &triangleWeights() const { return weights_; }

protected:
	// The weighted step: per-triangle weights from the projected-out residual,
	// then (sum_t w_t H_t)^-1 SD_po^T W e_po.
	bool step(Eigen::VectorXd &dp) override;

private:
	RobustFitOptions options_;
	double scale_ = 1; // grey levels: the residual that weighs fully
	std::vector<Eigen::MatrixXd> triangleHessians_; // SD_po^T SD_po over each triangle
	std::vector<int> triangleOf_;                   // per value (pixel and channel)
	std::vector<int> trianglePixels_;               // per triangle: value count

	// Per-iteration buffers.
	Eigen::VectorXf residual_;    // projected-out, per pixel
	Eigen::VectorXf weighted_;    // residual_ times its triangle's weight
	std::vector<double> sumSq_;   // per triangle
	std::vector<double> weights_; // per triangle
	Eigen::MatrixXd hessian_;
	Eigen::VectorXd gradient_;
	Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

} // namespace th
