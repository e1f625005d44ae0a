#pragma once

// Project-out inverse compositional AAM fitting (Matthews and Baker, "Active
// Appearance Models Revisited", IJCV 2004; the paper's reference [2] is its
// precursor). The error image is measured in the reference frame against the mean
// appearance with the appearance subspace projected out, so the steepest-descent
// images and the Gauss-Newton Hessian depend only on the model: they are computed
// once, when the fitter is built, and an iteration costs one warp of the image
// plus one (parameters x pixels) matrix-vector product.

#include <array>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "tracking/face_model.h"
#include "tracking/fitting_algorithm.h"

namespace th {

class ProjectOutInverseCompositional : public FittingAlgorithm
{
public:
	// Borrows `shape` and `level`, which must outlive the algorithm.
	ProjectOutInverseCompositional(const ShapeModel &shape, const FitLevel &level);

	const char *name() const override { return "project-out inverse compositional"; }
	LevelFit fit(const cv::Mat &grey, ShapeVector &shape, int maxIterations,
	             double tolerance) override;
	double residual(const cv::Mat &grey, const ShapeVector &shape) override;

	int numParams() const { return static_cast<int>(basis_.cols()); }

protected:
	// W(x; p) <- W(x; p) ∘ W(x; Δp)^-1, by moving the reference mesh by -Δp and
	// mapping it through the current piecewise affine warp, averaged over the
	// triangles around each vertex (Matthews and Baker, Section 4.1.2).
	// `current` is the whole mesh (landmarks and border); `out` the landmarks.
	void compose(const ShapeVector &current, const Eigen::VectorXd &dp, ShapeVector &out);
	// The image under `shape` (the landmarks; the border follows) into warped_.
	void warp(const cv::Mat &grey, const ShapeVector &shape);
	// Bring a shape back into the span of the shape model (pose + b_s within the
	// model's limits()); bs_ holds its b_s after.
	void constrain(ShapeVector &shape);
	// The pose and b_s that best explain `shape` (b_s into bs_, unclamped).
	SimilarityTransform shapeParams(const ShapeVector &shape);
	// Steepest-descent images of an appearance in the reference frame (pixels x
	// (4 + t_s)): its gradient times ∂W/∂p, the warp's Jacobian at the identity.
	Eigen::MatrixXf steepestDescent(const Eigen::VectorXf &appearance) const;
	// Residual and contrast of the image in warped_ (error_ filled from it).
	void measure(LevelFit &result);
	// The Gauss-Newton step from the image in warped_ (already warped at the
	// current shape) into `dp`; false when it is not finite. The only part of
	// an iteration a variant of project-out changes.
	virtual bool step(Eigen::VectorXd &dp);
	// H^-1 rhs for a Hessian computed once: by LDLT, or, where H is singular or
	// nearly (a pivot below 1e-9 of the largest: a model without texture in
	// some direction of motion, a flat region, a tiny reference frame), the
	// minimum-norm solution, which does not move along that direction where
	// LDLT would return garbage.
	static Eigen::MatrixXd solveConstantHessian(const Eigen::MatrixXd &hessian,
	                                            const Eigen::MatrixXd &rhs);
	// dp = H^-1 g by `ldlt` (sized for H, reused); false when H is not
	// factorisable or the step is not finite. For variants whose H changes.
	static bool solveStep(Eigen::LDLT<Eigen::MatrixXd> &ldlt, const Eigen::MatrixXd &hessian,
	                      const Eigen::VectorXd &gradient, Eigen::VectorXd &dp);
	// Takes the step `dp` of iteration `iteration`: composes and constrains it
	// into `shape`. True when no landmark moved `tolerance` or more: `result` is
	// then measured (at the last warp) and marked converged. The step is composed
	// on the mesh of the last warp(), which must have been taken at `shape` (as
	// fit() does: warp, step, advance).
	bool advance(const Eigen::VectorXd &dp, ShapeVector &shape, double tolerance, int iteration,
	             LevelFit &result);
	// After the last iteration: `result` measured at `shape`.
	void finish(const cv::Mat &grey, const ShapeVector &shape, LevelFit &result);

	const ShapeModel &shapeModel_;
	const FitLevel &level_;
	int numPoints_ = 0;  // landmarks
	int meshPoints_ = 0; // landmarks and the border's ring

	Eigen::MatrixXd basis_;   // 2 mesh x (4 + t_s): similarity then shape, orthonormal
	Eigen::VectorXf a0_;      // mean grey appearance
	Eigen::MatrixXf apo_;     // pixels x m: appearance subspace + gain + bias, orthonormal
	Eigen::MatrixXf sdpoT_;   // (4 + t_s) x pixels: SD_po^T, the projected-out SD images
	Eigen::MatrixXf update_;  // (4 + t_s) x pixels: H^-1 SD_po^T
	Eigen::VectorXf update0_; // update_ * a0_: the step is update_ * I(W) - update0_

	std::vector<std::array<double, 6>> refInverse_; // per triangle: reference -> barycentric
	std::vector<std::vector<int>> vertexTriangles_;

	// Per-iteration buffers (nothing is allocated while fitting).
	Eigen::VectorXf warped_, error_, coeff_, dpf_;
	Eigen::VectorXd dp_, delta_, local_, bs_;
	ShapeVector next_, instance_;
	ShapeVector meshShape_; // the landmarks and the border at the current shape
};

} // namespace th
