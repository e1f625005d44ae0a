#include "tracking/project_out_ic.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/QR>

namespace th {

namespace {

Eigen::MatrixXd orthonormalColumns(const Eigen::MatrixXd &m)
{
	Eigen::HouseholderQR<Eigen::MatrixXd> qr(m);
	return qr.householderQ() * Eigen::MatrixXd::Identity(m.rows(), m.cols());
}

} // namespace

ProjectOutInverseCompositional::ProjectOutInverseCompositional(const ShapeModel &shape,
                                                               const FitLevel &level)
        : shapeModel_(shape), level_(level), numPoints_(shape.numPoints()),
          meshPoints_(level.border.meshPoints(shape.numPoints()))
{
	const PiecewiseAffineWarp &warp = level.warp;
	const ShapeVector &s0 = warp.reference();
	const int n = numPoints_;
	const int mesh = meshPoints_;
	const int ts = shape.numParams();
	const int np = 4 + ts;

	// The warp's linear basis at the identity: the similarity of the reference
	// mesh (scale/rotation about its centroid, two translations), then the shape
	// modes, made orthonormal together. The border's ring moves with the
	// landmarks it is made of.
	Eigen::MatrixXd raw(2 * n, np);
	raw.leftCols(4) = similarityDirections(s0.head(2 * n));
	raw.rightCols(ts) = shape.components();
	basis_ = orthonormalColumns(level.border.extendedColumns(raw));

	// Steepest-descent images of the mean appearance.
	a0_ = level.grey.mean();
	const Eigen::MatrixXf sd = steepestDescent(a0_);

	// Project out the appearance subspace, and gain and bias, so that neither
	// appearance variation nor lighting changes pull the shape.
	const int ta = level.grey.numParams();
	const Eigen::Index nval = a0_.size(); // pixels times channels
	Eigen::MatrixXd app(nval, ta + 2);
	app.leftCols(ta) = level.grey.components().cast<double>();
	app.col(ta) = a0_.cast<double>().normalized();
	app.col(ta + 1) = Eigen::VectorXd::Ones(nval).normalized();
	apo_ = orthonormalColumns(app).cast<float>();
	const Eigen::MatrixXf sdpo = sd - apo_ * (apo_.transpose() * sd);
	sdpoT_ = sdpo.transpose();
	const Eigen::MatrixXd h = (sdpo.transpose() * sdpo).cast<double>();
	update_ = solveConstantHessian(h, sdpo.transpose().cast<double>()).cast<float>();

	// For composition: each triangle's map from reference coordinates to
	// barycentric weights, and the triangles around each vertex.
	const auto &tris = warp.triangulation().triangles();
	vertexTriangles_.assign(static_cast<size_t>(mesh), {});
	for (size_t ti = 0; ti < tris.size(); ++ti) {
		const auto &t = tris[ti];
		const double ax = s0[2 * t[0]], ay = s0[2 * t[0] + 1];
		const double bx = s0[2 * t[1]], by = s0[2 * t[1] + 1];
		const double cx = s0[2 * t[2]], cy = s0[2 * t[2] + 1];
		const double det = (by - cy) * (ax - cx) + (cx - bx) * (ay - cy);
		// l0 = m0 x + m1 y + m2; l1 = m3 x + m4 y + m5; l2 = 1 - l0 - l1
		refInverse_.push_back({ (by - cy) / det, (cx - bx) / det,
		                        (-(by - cy) * cx - (cx - bx) * cy) / det, (cy - ay) / det,
		                        (ax - cx) / det,
		                        (-(cy - ay) * cx - (ax - cx) * cy) / det });
		for (int v : t)
			vertexTriangles_[static_cast<size_t>(v)].push_back(static_cast<int>(ti));
	}

	update0_ = update_ * a0_;
	warped_.resize(nval);
	error_.resize(nval);
	coeff_.resize(apo_.cols());
	dp_.resize(np);
	dpf_.resize(np);
	delta_.resize(2 * mesh);
	local_.resize(2 * n);
	bs_.resize(ts);
	next_.resize(2 * n);
	instance_.resize(2 * n);
	meshShape_.resize(2 * mesh);
}

Eigen::MatrixXf
ProjectOutInverseCompositional::steepestDescent(const Eigen::VectorXf &appearance) const
{
	const PiecewiseAffineWarp &warp = level_.warp;
	const ShapeVector &s0 = warp.reference();
	const int np = static_cast<int>(basis_.cols());
	const int npix = warp.numPixels();
	// One channel (grey levels) or more (features), interleaved per pixel.
	const int channels = static_cast<int>(appearance.size() / npix);
	const cv::Mat &mask = warp.mask();
	auto inside = [&](int x, int y) {
		return x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<uint8_t>(y, x);
	};
	// Each channel's gradient in the reference frame, using only neighbours
	// inside the face region so that the border does not see the background.
	std::vector<cv::Mat> images(static_cast<size_t>(channels));
	{
		std::vector<float> plane(static_cast<size_t>(npix));
		for (int c = 0; c < channels; ++c) {
			for (int i = 0; i < npix; ++i)
				plane[static_cast<size_t>(i)] = appearance[channels * i + c];
			warp.toImage(plane.data(), 1, images[static_cast<size_t>(c)]);
		}
	}
	auto grad = [&](const cv::Mat &img, int x, int y, int dx, int dy) {
		const bool f = inside(x + dx, y + dy), b = inside(x - dx, y - dy);
		const float here = img.at<float>(y, x);
		if (f && b)
			return 0.5f *
			       (img.at<float>(y + dy, x + dx) - img.at<float>(y - dy, x - dx));
		if (f)
			return img.at<float>(y + dy, x + dx) - here;
		if (b)
			return here - img.at<float>(y - dy, x - dx);
		return 0.0f;
	};

	// Steepest-descent images: ∇A0 · ∂W/∂p, where ∂W/∂p at a pixel is the
	// barycentric blend of its triangle's vertex columns of the basis.
	const auto &tris = warp.triangulation().triangles();
	Eigen::MatrixXf sd(static_cast<Eigen::Index>(npix) * channels, np);
	std::vector<double> jx(static_cast<size_t>(np)), jy(static_cast<size_t>(np));
	for (int i = 0; i < npix; ++i) {
		const int x = warp.pixelX()[static_cast<size_t>(i)];
		const int y = warp.pixelY()[static_cast<size_t>(i)];
		const auto &t =
		        tris[static_cast<size_t>(warp.pixelTriangle()[static_cast<size_t>(i)])];
		double l[3];
		{
			const double ax = s0[2 * t[0]], ay = s0[2 * t[0] + 1];
			const double bx = s0[2 * t[1]], by = s0[2 * t[1] + 1];
			const double cx = s0[2 * t[2]], cy = s0[2 * t[2] + 1];
			const double det = (by - cy) * (ax - cx) + (cx - bx) * (ay - cy);
			l[0] = ((by - cy) * (x - cx) + (cx - bx) * (y - cy)) / det;
			l[1] = ((cy - ay) * (x - cx) + (ax - cx) * (y - cy)) / det;
			l[2] = 1 - l[0] - l[1];
		}
		for (int k = 0; k < np; ++k) {
			double ux = 0, uy = 0;
			for (int j = 0; j < 3; ++j) {
				ux += l[j] * basis_(2 * t[static_cast<size_t>(j)], k);
				uy += l[j] * basis_(2 * t[static_cast<size_t>(j)] + 1, k);
			}
			jx[static_cast<size_t>(k)] = ux;
			jy[static_cast<size_t>(k)] = uy;
		}
		for (int c = 0; c < channels; ++c) {
			const cv::Mat &img = images[static_cast<size_t>(c)];
			const double gx = grad(img, x, y, 1, 0), gy = grad(img, x, y, 0, 1);
			for (int k = 0; k < np; ++k)
				sd(channels * i + c, k) =
				        static_cast<float>(gx * jx[static_cast<size_t>(k)] +
				                           gy * jy[static_cast<size_t>(k)]);
		}
	}

	return sd;
}

void ProjectOutInverseCompositional::compose(const ShapeVector &current, const Eigen::VectorXd &dp,
                                             ShapeVector &out)
{
	const ShapeVector &s0 = level_.warp.reference();
	const auto &tris = level_.warp.triangulation().triangles();
	delta_.noalias() = basis_ * dp;
	for (int v = 0; v < numPoints_; ++v) {
		const double qx = s0[2 * v] - delta_[2 * v], qy = s0[2 * v + 1] - delta_[2 * v + 1];
		double sx = 0, sy = 0;
		const auto &around = vertexTriangles_[static_cast<size_t>(v)];
		for (int ti : around) {
			const auto &m = refInverse_[static_cast<size_t>(ti)];
			const auto &t = tris[static_cast<size_t>(ti)];
			const double l0 = m[0] * qx + m[1] * qy + m[2];
			const double l1 = m[3] * qx + m[4] * qy + m[5];
			const double l2 = 1 - l0 - l1;
			sx += l0 * current[2 * t[0]] + l1 * current[2 * t[1]] +
			      l2 * current[2 * t[2]];
			sy += l0 * current[2 * t[0] + 1] + l1 * current[2 * t[1] + 1] +
			      l2 * current[2 * t[2] + 1];
		}
		const double k = around.empty() ? 0 : 1.0 / static_cast<double>(around.size());
		out[2 * v] = around.empty() ? current[2 * v] : sx * k;
		out[2 * v + 1] = around.empty() ? current[2 * v + 1] : sy * k;
	}
}

SimilarityTransform ProjectOutInverseCompositional::shapeParams(const ShapeVector &shape)
{
	const ShapeVector &mean = shapeModel_.mean();
	const Eigen::MatrixXd &p = shapeModel_.components();
	bs_.setZero();
	SimilarityTransform pose;
	for (int round = 0; round < 2; ++round) {
		instance_.noalias() = p * bs_;
		instance_ += mean;
		pose = alignSimilarity(instance_, shape);
		pose.inverse().apply(shape.data(), local_.data(), numPoints_);
		local_ -= mean;
		bs_.noalias() = p.transpose() * local_;
	}
	return pose;
}

void ProjectOutInverseCompositional::constrain(ShapeVector &shape)
{
	const ShapeVector &mean = shapeModel_.mean();
	const Eigen::MatrixXd &p = shapeModel_.components();
	const SimilarityTransform pose = shapeParams(shape);
	shapeModel_.clampParams(bs_);
	instance_.noalias() = p * bs_;
	instance_ += mean;
	pose.apply(instance_.data(), shape.data(), numPoints_);
}

void ProjectOutInverseCompositional::measure(LevelFit &result)
{
	error_ = warped_ - a0_;
	// |e_po|^2 = |e|^2 - |A^T e|^2 since the projected-out basis is orthonormal.
	coeff_.noalias() = apo_.transpose() * error_;
	const double e2 = static_cast<double>(error_.squaredNorm());
	const double c2 = static_cast<double>(coeff_.squaredNorm());
	const double n = static_cast<double>(error_.size());
	result.residual = std::sqrt(std::max(0.0, e2 - c2) / n);
	const double mean = static_cast<double>(warped_.sum()) / n;
	const double m2 = static_cast<double>(warped_.squaredNorm()) / n;
	result.contrast = std::sqrt(std::max(0.0, m2 - mean * mean));
}

void ProjectOutInverseCompositional::warp(const cv::Mat &grey, const ShapeVector &shape)
{
	level_.border.extend(shape, meshShape_);
	level_.warp.warpToReference(grey, meshShape_, warped_.data());
}

double ProjectOutInverseCompositional::residual(const cv::Mat &grey, const ShapeVector &shape)
{
	warp(grey, shape);
	LevelFit f;
	measure(f);
	return f.residual;
}

bool ProjectOutInverseCompositional::advance(const Eigen::VectorXd &dp, ShapeVector &shape,
                                             double tolerance, int iteration, LevelFit &result)
{
	compose(meshShape_, dp, next_);
	constrain(next_);
	double moved = 0;
	for (int v = 0; v < numPoints_; ++v)
		moved = std::max(moved, std::hypot(next_[2 * v] - shape[2 * v],
		                                   next_[2 * v + 1] - shape[2 * v + 1]));
	result.iterations = iteration + 1;
	if (moved < tolerance) {
		// The last warp was taken less than `tolerance` from where the shape
		// ends: measure there instead of warping once more.
		measure(result);
		shape = next_;
		result.converged = true;
		return true;
	}
	shape = next_;
	return false;
}

void ProjectOutInverseCompositional::finish(const cv::Mat &grey, const ShapeVector &shape,
                                            LevelFit &result)
{
	warp(grey, shape);
	measure(result);
}

Eigen::MatrixXd ProjectOutInverseCompositional::solveConstantHessian(const Eigen::MatrixXd &hessian,
                                                                     const Eigen::MatrixXd &rhs)
{
	// A direction is dead when its pivot is below kFloor of the largest, in
	// either factorisation: the decomposition's own default (about machine
	// epsilon) would invert what LDLT was refused for, taking the same huge step.
	constexpr double kFloor = 1e-9;
	const Eigen::LDLT<Eigen::MatrixXd> ldlt(hessian);
	const double floor = kFloor * std::max(1e-300, hessian.diagonal().maxCoeff());
	if (ldlt.info() == Eigen::Success && ldlt.isPositive() && ldlt.vectorD().minCoeff() > floor)
		return ldlt.solve(rhs);
	// The threshold must be set before the decomposition, which truncates to
	// the rank it finds.
	Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(hessian.rows(), hessian.cols());
	cod.setThreshold(kFloor);
	cod.compute(hessian);
	return cod.solve(rhs);
}

bool ProjectOutInverseCompositional::solveStep(Eigen::LDLT<Eigen::MatrixXd> &ldlt,
                                               const Eigen::MatrixXd &hessian,
                                               const Eigen::VectorXd &gradient, Eigen::VectorXd &dp)
{
	ldlt.compute(hessian);
	if (ldlt.info() != Eigen::Success)
		return false;
	dp = ldlt.solve(gradient);
	return dp.allFinite();
}

bool ProjectOutInverseCompositional::step(Eigen::VectorXd &dp)
{
	// Δp = H^-1 SD_po^T (I(W(x; p)) - A0): A0's part is precomputed.
	dpf_.noalias() = update_ * warped_;
	dpf_ -= update0_;
	dp = dpf_.cast<double>();
	return dp.allFinite();
}

LevelFit ProjectOutInverseCompositional::fit(const cv::Mat &grey, ShapeVector &shape,
                                             int maxIterations, double tolerance)
{
	LevelFit result;
	for (int it = 0; it < maxIterations; ++it) {
		warp(grey, shape);
		if (!step(dp_))
			break; // a non-finite image or shape: leave the shape where it was
		if (advance(dp_, shape, tolerance, it, result))
			return result;
	}
	finish(grey, shape, result);
	return result;
}

} // namespace th
