#pragma once

// The smoothing splines of Section 5 ([10], de Boor): after the blended units are
// concatenated and sampled at the frame rate, a smoothing spline is fitted through
// every parameter so that the joins between units become smooth.
//
// On uniformly spaced samples the cubic smoothing spline's fitted values are the
// solution of a penalised least-squares problem; we use its discrete form (the
// Whittaker-Henderson smoother),
//     minimise  sum_i (y_i - f_i)^2 + lambda * sum_i (f_{i-1} - 2 f_i + f_{i+1})^2,
// i.e. (I + lambda D'D) f = y with D the second-difference operator. Its
// frequency response away from the ends is H(w) = 1 / (1 + 16 lambda sin^4(w/2)),
// the discrete counterpart of the cubic spline's 1 / (1 + lambda' w^4): it passes
// straight lines unchanged, leaves slow movements alone and damps fast ones.
//
// The smoothing is set in physical terms, the cut-off frequency in Hz where the
// gain falls to one half, so the same setting smooths the same way at any frame
// rate (lambda = 1 / (16 sin^4(pi f_c / f_s))).
//
// Samples may carry weights w_i, as in de Boor's smoothing spline: minimise
// sum_i w_i (y_i - f_i)^2 + lambda * sum_i (second difference)^2, i.e.
// (W + lambda D'D) f = W y. A sample of weight w holds the curve about as firmly
// as w neighbouring samples of weight one would: where the signal must reach a
// value (the lips meeting on /p b m/) the fit follows it, where it need not, the
// smoothing is as before.

#include <span>
#include <vector>

#include <Eigen/Core>

#include "platform/error.h"

namespace th {

class SmoothingSpline
{
public:
	SmoothingSpline() = default;

	// Prepares the smoother for `samples` samples at `sampleRate` Hz with the gain
	// one half at `cutoffHz` (a cut-off at or above the Nyquist frequency is taken
	// as the Nyquist frequency, the lightest smoothing there is). Reuses the
	// buffers of an earlier configuration: after the first, configuring the same or
	// a smaller length allocates nothing. `weights`: one per sample, or none (all
	// one). Errors (InvalidArgument): samples < 1, sampleRate or cutoffHz not
	// positive and finite, weights of another count or not positive and finite.
	Status configure(int samples, double sampleRate, double cutoffHz,
	                 std::span<const double> weights = {});

	static Result<SmoothingSpline> create(int samples, double sampleRate, double cutoffHz);

	// lambda for a cut-off: 1 / (16 sin^4(pi f_c / f_s)), f_c clamped to f_s / 2.
	static double lambdaFor(double sampleRate, double cutoffHz);

	int samples() const { return n_; }
	double lambda() const { return lambda_; }
	// Gain at `hz` of the smoother away from the ends of the signal, with unit
	// weights.
	double gain(double hz) const;

	// Smooths `samples()` values read from `in` with `stride` doubles between them
	// into `out` (same stride; in == out is allowed). Allocates nothing.
	void smooth(const double *in, double *out, Eigen::Index stride = 1) const;
	// Every column of `m` (m.rows() == samples()) in place.
	void smoothColumns(Eigen::Ref<Eigen::MatrixXd> m) const;

private:
	int n_ = 0;
	double sampleRate_ = 0;
	double lambda_ = 0;
	// A = I + lambda D'D is symmetric, positive definite and pentadiagonal. Its
	// factorisation A = L diag(d) L' keeps the band: L has ones on the diagonal,
	// l1_ below it and l2_ two below (l1_[i] = L(i, i-1), l2_[i] = L(i, i-2)).
	std::vector<double> d_, l1_, l2_;
	std::vector<double> w_; // the weights; empty: all one
};

} // namespace th
