#include "synth/smoothing_spline.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <string>

namespace th {

// The band solver is written by hand: Eigen has no banded Cholesky, and its sparse
// Cholesky (SimplicialLDLT) would run a fill-reducing ordering that is pointless for
// a band, and allocate on every solve, where this is 5n multiply-adds per signal
// and allocates nothing (tests check it against Eigen's dense LDLT).

double SmoothingSpline::lambdaFor(double sampleRate, double cutoffHz)
{
	const double ratio = std::min(cutoffHz / sampleRate, 0.5);
	const double s = std::sin(std::numbers::pi * ratio);
	return 1.0 / (16.0 * s * s * s * s);
}

Status SmoothingSpline::configure(int samples, double sampleRate, double cutoffHz,
                                  std::span<const double> weights)
{
	if (samples < 1)
		return Error{ ErrorCode::InvalidArgument,
			      "smoothing spline: needs at least one sample, got " +
			              std::to_string(samples) };
	if (!(sampleRate > 0) || !std::isfinite(sampleRate) || !(cutoffHz > 0) ||
	    !std::isfinite(cutoffHz))
		return Error{ ErrorCode::InvalidArgument,
			      "smoothing spline: sample rate and cut-off must be positive, got " +
			              std::to_string(sampleRate) + " Hz and " +
			              std::to_string(cutoffHz) + " Hz" };
	if (!weights.empty() && weights.size() != static_cast<size_t>(samples))
		return Error{ ErrorCode::InvalidArgument,
			      "smoothing spline: " + std::to_string(weights.size()) +
			              " weights for " + std::to_string(samples) + " samples" };
	for (double w : weights)
		if (!(w > 0) || !std::isfinite(w))
			return Error{
				ErrorCode::InvalidArgument,
				"smoothing spline: weights must be positive and finite, got " +
				        std::to_string(w)
			};
	n_ = samples;
	sampleRate_ = sampleRate;
	lambda_ = lambdaFor(sampleRate, cutoffHz);
	const size_t n = static_cast<size_t>(samples);
	w_.assign(weights.begin(), weights.end());
	// The band of A = W + lambda D'D, built row by row of D (coefficients 1 -2 1):
	// d_ holds the diagonal, l1_ A(i, i-1) and l2_ A(i, i-2) until factorised.
	d_.assign(n, 0.0);
	l1_.assign(n, 0.0);
	l2_.assign(n, 0.0);
	for (size_t r = 0; r + 2 < n; ++r) {
		d_[r] += 1;
		d_[r + 1] += 4;
		d_[r + 2] += 1;
		l1_[r + 1] -= 2;
		l1_[r + 2] -= 2;
		l2_[r + 2] += 1;
	}
	for (size_t i = 0; i < n; ++i) {
		d_[i] = (w_.empty() ? 1.0 : w_[i]) + lambda_ * d_[i];
		l1_[i] *= lambda_;
		l2_[i] *= lambda_;
	}
	// A = L diag(d) L', in place: A(i,i-2) = l2_i d_{i-2}, A(i,i-1) = l2_i d_{i-2}
	// l1_{i-1} + l1_i d_{i-1}, A(i,i) = l2_i^2 d_{i-2} + l1_i^2 d_{i-1} + d_i.
	for (size_t i = 0; i < n; ++i) {
		if (i >= 2)
			l2_[i] /= d_[i - 2];
		if (i >= 1) {
			const double back = i >= 2 ? l2_[i] * d_[i - 2] * l1_[i - 1] : 0.0;
			l1_[i] = (l1_[i] - back) / d_[i - 1];
		}
		double di = d_[i];
		if (i >= 1)
			di -= l1_[i] * l1_[i] * d_[i - 1];
		if (i >= 2)
			di -= l2_[i] * l2_[i] * d_[i - 2];
		d_[i] = di;
	}
	return {};
}

Result<SmoothingSpline> SmoothingSpline::create(int samples, double sampleRate, double cutoffHz)
{
	SmoothingSpline s;
	Status st = s.configure(samples, sampleRate, cutoffHz);
	if (!st)
		return st.error();
	return s;
}

double SmoothingSpline::gain(double hz) const
{
	const double s = std::sin(std::numbers::pi * hz / sampleRate_);
	return 1.0 / (1.0 + 16.0 * lambda_ * s * s * s * s);
}

void SmoothingSpline::smooth(const double *in, double *out, Eigen::Index stride) const
{
	const Eigen::Index n = n_;
	// Forward substitution L z = W y, then diag(d): z /= d, then back substitution
	// L' x = z; out holds z and then x.
	for (Eigen::Index i = 0; i < n; ++i) {
		double z = in[i * stride];
		if (!w_.empty())
			z *= w_[static_cast<size_t>(i)];
		if (i >= 1)
			z -= l1_[static_cast<size_t>(i)] * out[(i - 1) * stride];
		if (i >= 2)
			z -= l2_[static_cast<size_t>(i)] * out[(i - 2) * stride];
		out[i * stride] = z;
	}
	for (Eigen::Index i = 0; i < n; ++i)
		out[i * stride] /= d_[static_cast<size_t>(i)];
	for (Eigen::Index i = n - 1; i >= 0; --i) {
		double x = out[i * stride];
		if (i + 1 < n)
			x -= l1_[static_cast<size_t>(i + 1)] * out[(i + 1) * stride];
		if (i + 2 < n)
			x -= l2_[static_cast<size_t>(i + 2)] * out[(i + 2) * stride];
		out[i * stride] = x;
	}
}

void SmoothingSpline::smoothColumns(Eigen::Ref<Eigen::MatrixXd> m) const
{
	assert(m.rows() == n_);
	for (Eigen::Index c = 0; c < m.cols(); ++c)
		smooth(m.col(c).data(), m.col(c).data(), 1);
}

} // namespace th
