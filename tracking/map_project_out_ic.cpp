#include "tracking/map_project_out_ic.h"

#include <algorithm>

#include <Eigen/LU>

namespace th {

MapProjectOutInverseCompositional::MapProjectOutInverseCompositional(const ShapeModel &shape,
                                                                     const FitLevel &level,
                                                                     double weight)
        : ProjectOutInverseCompositional(shape, level), weight_(std::max(0.0, weight))
{
	const int ts = shape.numParams();
	const int np = numParams();
	prior_ = Eigen::MatrixXd::Zero(np, ts);
	const double lambda = weight_ * level.residualScale * level.residualScale;
	if (!(lambda > 0) || ts == 0)
		return;

	// The step's parameters are coordinates in basis_, the similarity and the
	// modes made orthonormal together; the modes' own coordinates are the last
	// t_s of R^-1 Δp, where the raw directions = basis_ R. A mode's coordinate
	// is in this level's reference pixels: L b_i for L = level.scale, so the
	// inverse composition changes b_s by -T Δp / L, T = those rows of R^-1.
	const int n = shape.numPoints();
	Eigen::MatrixXd raw(2 * n, np);
	raw.leftCols(4) = similarityDirections(level.warp.reference().head(2 * n));
	raw.rightCols(ts) = shape.components();
	const Eigen::MatrixXd r = basis_.transpose() * level.border.extendedColumns(raw);
	const Eigen::MatrixXd t = r.inverse().bottomRows(ts);

	// Eq.: (H + T^T D T) Δp = SD_po^T e + T^T D L b_s, D = λ / (L² σ²).
	const double l = level.scale;
	Eigen::VectorXd d(ts);
	for (int i = 0; i < ts; ++i)
		d[i] = lambda / (l * l * std::max(1e-12, shape.variances()[i]));
	// One solve for both: [update_ | prior_] = H_map^-1 [SD_po^T | T^T D L]. The
	// prior makes H positive definite along every mode; the similarity's
	// directions keep project-out's safeguard against a textureless model.
	const Eigen::Index nval = sdpoT_.cols();
	Eigen::MatrixXd rhs(np, nval + ts);
	rhs.leftCols(nval) = sdpoT_.cast<double>();
	rhs.rightCols(ts) = t.transpose() * (d * l).asDiagonal();
	const Eigen::MatrixXd h = rhs.leftCols(nval) * rhs.leftCols(nval).transpose() +
	                          t.transpose() * d.asDiagonal() * t;
	const Eigen::MatrixXd x = solveConstantHessian(h, rhs);
	update_ = x.leftCols(nval).cast<float>();
	prior_ = x.rightCols(ts);
	update0_ = update_ * a0_;
}

LevelFit MapProjectOutInverseCompositional::fit(const cv::Mat &grey, ShapeVector &shape,
                                                int maxIterations, double tolerance)
{
	// The prior's pull at the first iteration needs the starting shape's b_s;
	// each later one finds it from advance(), which constrains the shape.
	shapeParams(shape);
	return ProjectOutInverseCompositional::fit(grey, shape, maxIterations, tolerance);
}

bool MapProjectOutInverseCompositional::step(Eigen::VectorXd &dp)
{
	if (!ProjectOutInverseCompositional::step(dp))
		return false;
	dp.noalias() += prior_ * bs_;
	return dp.allFinite();
}

} // namespace th
