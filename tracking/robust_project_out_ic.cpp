#include "tracking/robust_project_out_ic.h"

#include <algorithm>
#include <cmath>

namespace th {

RobustProjectOutInverseCompositional::RobustProjectOutInverseCompositional(
        const ShapeModel &shape, const FitLevel &level, const RobustFitOptions &options)
        : ProjectOutInverseCompositional(shape, level), options_(options), ldlt_(sdpoT_.rows())
{
	const PiecewiseAffineWarp &warp = level.warp;
	const Eigen::Index nval = sdpoT_.cols(); // pixels times feature channels
	const Eigen::Index channels = nval / warp.numPixels();
	const Eigen::Index np = sdpoT_.rows();
	const size_t triangles = warp.triangulation().triangles().size();
	// A model that never measured its residual on unseen faces weighs by its
	// own grey-level spread instead.
	scale_ = level.residualScale > 0 ? level.residualScale : 10.0;
	// Every value of a pixel (each of its channels) counts in its triangle.
	triangleOf_.resize(static_cast<size_t>(nval));
	for (Eigen::Index i = 0; i < nval; ++i)
		triangleOf_[static_cast<size_t>(i)] =
		        warp.pixelTriangle()[static_cast<size_t>(i / channels)];
	trianglePixels_.assign(triangles, 0);
	triangleHessians_.assign(triangles, Eigen::MatrixXd::Zero(np, np));
	Eigen::VectorXd column(np);
	for (Eigen::Index i = 0; i < nval; ++i) {
		const auto t = static_cast<size_t>(triangleOf_[static_cast<size_t>(i)]);
		column = sdpoT_.col(i).cast<double>();
		triangleHessians_[t].noalias() += column * column.transpose();
		++trianglePixels_[t];
	}
	residual_.resize(nval);
	weighted_.resize(nval);
	sumSq_.assign(triangles, 0.0);
	weights_.assign(triangles, 1.0);
	hessian_.resize(np, np);
	gradient_.resize(np);
}

bool RobustProjectOutInverseCompositional::step(Eigen::VectorXd &dp)
{
	const double limit = options_.huberK * scale_;
	// e_po = (I - A A^T)(I(W) - A0).
	error_ = warped_ - a0_;
	coeff_.noalias() = apo_.transpose() * error_;
	residual_ = error_;
	residual_.noalias() -= apo_ * coeff_;
	// One Huber weight per triangle, from its RMS projected-out residual.
	std::fill(sumSq_.begin(), sumSq_.end(), 0.0);
	for (Eigen::Index i = 0; i < residual_.size(); ++i) {
		const double r = static_cast<double>(residual_[i]);
		sumSq_[static_cast<size_t>(triangleOf_[static_cast<size_t>(i)])] += r * r;
	}
	hessian_.setZero();
	for (size_t t = 0; t < weights_.size(); ++t) {
		const int n = trianglePixels_[t];
		const double rms = n > 0 ? std::sqrt(sumSq_[t] / n) : 0.0;
		weights_[t] = rms > limit ? limit / rms : 1.0;
		if (n > 0)
			hessian_.noalias() += weights_[t] * triangleHessians_[t];
	}
	for (Eigen::Index i = 0; i < residual_.size(); ++i)
		weighted_[i] = static_cast<float>(
		        weights_[static_cast<size_t>(triangleOf_[static_cast<size_t>(i)])] *
		        static_cast<double>(residual_[i]));
	dpf_.noalias() = sdpoT_ * weighted_;
	gradient_ = dpf_.cast<double>();
	return solveStep(ldlt_, hessian_, gradient_, dp);
}

} // namespace th
