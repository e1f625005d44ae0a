#pragma once

// The point distribution model of Section 3: x ≈ x̄ + P_s b_s, trained by
// generalised Procrustes alignment and PCA of hand-placed landmarks (Cootes et
// al.), with the similarity transform (scale, rotation, translation) as separate
// pose parameters: an image shape is pose(x̄ + P_s b_s).

#include <vector>

#include <Eigen/Core>

#include "platform/error.h"
#include "tracking/similarity_transform.h"

namespace th {

// How far the fitters let a shape parameter go, in standard deviations of
// its mode over the training shapes, unless the model says otherwise (Cootes
// et al.'s ±3).
inline constexpr double kShapeLimitSds = 3.0;
// The widest limit a model may hold: beyond it the box no longer bounds a fit.
inline constexpr double kMaxShapeLimitSds = 100.0;

struct ShapeModelOptions {
	double varianceShare = 0.95; // the paper's "typically 95%"
	int maxComponents = 0;       // 0: as many as the share needs
	// The limit of every trained mode (limits()), in (0, kMaxShapeLimitSds].
	double limitSds = kShapeLimitSds;
};

class ShapeModel
{
public:
	ShapeModel() = default;

	// `shapes` are image shapes (2N each, the same N, at least 3 of them).
	static Result<ShapeModel> train(const std::vector<ShapeVector> &shapes,
	                                const ShapeModelOptions &options = {});
	// From stored parts (model files); validates dimensions.
	static Result<ShapeModel> fromParts(ShapeVector mean, Eigen::MatrixXd components,
	                                    Eigen::VectorXd variances);

	int numPoints() const { return static_cast<int>(mean_.size() / 2); }
	int numParams() const { return static_cast<int>(components_.cols()); }

	// The mean shape in the model frame: centred on the origin, RMS radius 1.
	const ShapeVector &mean() const { return mean_; }
	// P_s: 2N x t_s, orthonormal columns.
	const Eigen::MatrixXd &components() const { return components_; }
	// Variance of each b_s component over the training shapes.
	const Eigen::VectorXd &variances() const { return variances_; }
	// How far the fitters let each b_s component go, in its standard
	// deviations: the box clampParams() keeps shapes in.
	const Eigen::VectorXd &limits() const { return limits_; }
	// One limit a mode, each in (0, kMaxShapeLimitSds] (model files);
	// Corrupt otherwise.
	Status setLimits(const Eigen::VectorXd &limits);

	// x̄ + P_s b_s, in the model frame.
	ShapeVector instance(const Eigen::VectorXd &bs) const;
	// pose(x̄ + P_s b_s), in image pixels.
	ShapeVector instance(const Eigen::VectorXd &bs, const SimilarityTransform &pose) const;

	// The pose and b_s that best reproduce an image shape.
	void project(const ShapeVector &shape, Eigen::VectorXd &bs,
	             SimilarityTransform &pose) const;

	// Appends a mode along `direction` (2N, model frame) made orthogonal to the
	// pose and to the modes there are: a way faces are known to move that the
	// training shapes need not show (tracking/eye_closure.h). Its standard
	// deviation is such that `sds` of them make the part of `direction` left
	// after the others, and the fitters let it go that far and no further.
	// InvalidArgument for a direction of the wrong size, one (nearly) within
	// pose and the modes, or `sds` outside (0, kMaxShapeLimitSds].
	Status addMode(const ShapeVector &direction, double sds = kShapeLimitSds);

	// b_s brought within each mode's limit: the box the fitters keep their
	// shapes in.
	void clampParams(Eigen::VectorXd &bs) const;
	// The same within ±sds standard deviations of every mode.
	void clampParams(Eigen::VectorXd &bs, double sds) const;
	// Mahalanobis distance of b_s, squared: how plausible a shape is.
	double mahalanobis2(const Eigen::VectorXd &bs) const;

private:
	ShapeVector mean_;
	Eigen::MatrixXd components_;
	Eigen::VectorXd variances_;
	Eigen::VectorXd limits_;
};

} // namespace th
