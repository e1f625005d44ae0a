#include "synth/hermite_trajectory.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

namespace th {

// Written by hand: Eigen's unsupported Splines module fits interpolating
// B-splines whose smoothness makes them overshoot (exactly what Section 4 wants
// to avoid), OpenCV has no curve interpolation, and Boost's pchip (not a
// dependency of this project) is one-dimensional, so a take's 30-odd parameters
// would each search for their interval. The method is small and well known:
// Fritsch & Carlson (1980) monotone piecewise cubic Hermite interpolation with the
// tangents of Fritsch & Butland (1984) / Brodlie, as in Moler's pchip.

namespace {

// Interior tangent from the slopes of the two intervals either side (h: their
// lengths): zero at a local extremum or a flat step, otherwise the weighted
// harmonic mean, which is at most three times the smaller slope, the
// Fritsch–Carlson condition for a monotone cubic on both intervals.
double interiorTangent(double hLeft, double hRight, double dLeft, double dRight)
{
	if (dLeft == 0 || dRight == 0 || (dLeft > 0) != (dRight > 0))
		return 0;
	const double w1 = 2 * hRight + hLeft;
	const double w2 = hRight + 2 * hLeft;
	return (w1 + w2) / (w1 / dLeft + w2 / dRight);
}

// End tangent: the non-centred three-point estimate, made shape-preserving
// (pchip's end condition): zero if it points against the first slope, at most
// three times that slope where the data turn in the next interval.
double endTangent(double h0, double h1, double d0, double d1)
{
	double d = ((2 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
	if ((d > 0) != (d0 > 0) || d0 == 0)
		d = 0;
	else if ((d0 > 0) != (d1 > 0) && std::abs(d) > std::abs(3 * d0))
		d = 3 * d0;
	return d;
}

Status checkTimes(const std::vector<double> &times)
{
	if (times.empty())
		return Error{ ErrorCode::InvalidArgument, "Hermite trajectory: no samples" };
	for (size_t i = 0; i < times.size(); ++i) {
		if (!std::isfinite(times[i]))
			return Error{ ErrorCode::InvalidArgument, "Hermite trajectory: time " +
				                                          std::to_string(i) +
				                                          " is not finite" };
		if (i > 0 && !(times[i] > times[i - 1]))
			return Error{ ErrorCode::InvalidArgument,
				      "Hermite trajectory: times do not increase at sample " +
				              std::to_string(i) };
	}
	return {};
}

} // namespace

Result<HermiteTrajectory> HermiteTrajectory::fit(std::vector<double> times,
                                                 const Eigen::Ref<const Eigen::MatrixXd> &values)
{
	if (Status s = checkTimes(times); !s)
		return s.error();
	if (static_cast<size_t>(values.rows()) != times.size())
		return Error{ ErrorCode::InvalidArgument,
			      "Hermite trajectory: " + std::to_string(values.rows()) +
			              " samples for " + std::to_string(times.size()) + " times" };
	if (!values.allFinite())
		return Error{ ErrorCode::InvalidArgument,
			      "Hermite trajectory: a sample is not finite" };

	HermiteTrajectory h;
	h.times_ = std::move(times);
	h.values_ = values;
	const auto n = static_cast<Eigen::Index>(h.times_.size());
	const Eigen::Index dims = values.cols();
	h.tangents_.setZero(n, dims);
	if (n == 1)
		return h;
	if (n == 2) {
		// A straight line: exact, and trivially monotone.
		const double len = h.times_[1] - h.times_[0];
		for (Eigen::Index k = 0; k < dims; ++k) {
			const double d = (h.values_(1, k) - h.values_(0, k)) / len;
			h.tangents_(0, k) = d;
			h.tangents_(1, k) = d;
		}
		return h;
	}
	for (Eigen::Index k = 0; k < dims; ++k) {
		auto slope = [&](Eigen::Index i) {
			return (h.values_(i + 1, k) - h.values_(i, k)) /
			       (h.times_[static_cast<size_t>(i + 1)] -
			        h.times_[static_cast<size_t>(i)]);
		};
		auto len = [&](Eigen::Index i) {
			return h.times_[static_cast<size_t>(i + 1)] -
			       h.times_[static_cast<size_t>(i)];
		};
		for (Eigen::Index i = 1; i + 1 < n; ++i)
			h.tangents_(i, k) =
			        interiorTangent(len(i - 1), len(i), slope(i - 1), slope(i));
		h.tangents_(0, k) = endTangent(len(0), len(1), slope(0), slope(1));
		h.tangents_(n - 1, k) =
		        endTangent(len(n - 2), len(n - 3), slope(n - 2), slope(n - 3));
	}
	return h;
}

Result<HermiteTrajectory> HermiteTrajectory::fromNodes(std::vector<double> times, Matrix values,
                                                       Matrix tangents)
{
	if (Status s = checkTimes(times); !s)
		return s.error();
	if (static_cast<size_t>(values.rows()) != times.size() ||
	    tangents.rows() != values.rows() || tangents.cols() != values.cols())
		return Error{ ErrorCode::InvalidArgument,
			      "Hermite trajectory: nodes, values and tangents differ in size" };
	if (!values.allFinite() || !tangents.allFinite())
		return Error{ ErrorCode::InvalidArgument,
			      "Hermite trajectory: a value or tangent is not finite" };
	HermiteTrajectory h;
	h.times_ = std::move(times);
	h.values_ = std::move(values);
	h.tangents_ = std::move(tangents);
	return h;
}

size_t HermiteTrajectory::interval(double t) const
{
	// The last node not after t, but never the last node itself.
	const auto it = std::upper_bound(times_.begin(), times_.end(), t);
	const auto i = static_cast<size_t>(std::max<std::ptrdiff_t>(it - times_.begin() - 1, 0));
	return std::min(i, times_.size() - 2);
}

HermiteTrajectory::Basis HermiteTrajectory::basis(double t) const
{
	assert(times_.size() >= 2);
	Basis b;
	if (!(t > times_.front())) { // also NaN: the first sample
		b.row = 0;
		b.h00 = 1;
		return b;
	}
	if (t >= times_.back()) {
		b.row = static_cast<Eigen::Index>(times_.size() - 2);
		b.h01 = 1;
		return b;
	}
	const size_t i = interval(t);
	const double h = times_[i + 1] - times_[i];
	const double s = (t - times_[i]) / h;
	// The cubic Hermite basis on [0, 1]; tangents are per second, hence * h.
	const double s2 = s * s;
	const double s3 = s2 * s;
	b.row = static_cast<Eigen::Index>(i);
	b.h00 = 2 * s3 - 3 * s2 + 1;
	b.h10 = (s3 - 2 * s2 + s) * h;
	b.h01 = -2 * s3 + 3 * s2;
	b.h11 = (s3 - s2) * h;
	return b;
}

void HermiteTrajectory::evaluate(double t, std::span<double> out) const
{
	assert(!empty() && out.size() >= static_cast<size_t>(dims()));
	const auto dims = static_cast<size_t>(values_.cols());
	if (times_.size() == 1) {
		std::copy_n(values_.row(0).data(), dims, out.data());
		return;
	}
	const Basis b = basis(t);
	const double *p0 = values_.row(b.row).data();
	const double *p1 = values_.row(b.row + 1).data();
	const double *m0 = tangents_.row(b.row).data();
	const double *m1 = tangents_.row(b.row + 1).data();
	for (size_t k = 0; k < dims; ++k)
		out[k] = b.h00 * p0[k] + b.h10 * m0[k] + b.h01 * p1[k] + b.h11 * m1[k];
}

double HermiteTrajectory::evaluate(double t, int dim) const
{
	assert(!empty() && dim >= 0 && dim < dims());
	const auto k = static_cast<Eigen::Index>(dim);
	if (times_.size() == 1)
		return values_(0, k);
	const Basis b = basis(t);
	return b.h00 * values_(b.row, k) + b.h10 * tangents_(b.row, k) +
	       b.h01 * values_(b.row + 1, k) + b.h11 * tangents_(b.row + 1, k);
}

Eigen::VectorXd HermiteTrajectory::operator()(double t) const
{
	Eigen::VectorXd v(dims());
	evaluate(t, std::span<double>(v.data(), static_cast<size_t>(v.size())));
	return v;
}

namespace {

double sampleTime(double t0, double t1, int n, int i)
{
	// Ends exactly at t0 and t1 (no accumulated rounding at the far end).
	if (n <= 1 || i == 0)
		return t0;
	if (i == n - 1)
		return t1;
	return t0 + (t1 - t0) * static_cast<double>(i) / static_cast<double>(n - 1);
}

} // namespace

void HermiteTrajectory::sample(double t0, double t1, int n, std::span<double> out) const
{
	const auto d = static_cast<size_t>(dims());
	assert(n >= 0 && out.size() >= static_cast<size_t>(n) * d);
	for (int i = 0; i < n; ++i)
		evaluate(sampleTime(t0, t1, n, i), out.subspan(static_cast<size_t>(i) * d, d));
}

void HermiteTrajectory::sample(double t0, double t1, Eigen::Ref<Eigen::MatrixXd> out) const
{
	assert(out.cols() == dims());
	const auto n = static_cast<int>(out.rows());
	for (int i = 0; i < n; ++i) {
		const double t = sampleTime(t0, t1, n, i);
		if (times_.size() == 1) {
			out.row(i) = values_.row(0);
			continue;
		}
		const Basis b = basis(t);
		out.row(i) = b.h00 * values_.row(b.row) + b.h10 * tangents_.row(b.row) +
		             b.h01 * values_.row(b.row + 1) + b.h11 * tangents_.row(b.row + 1);
	}
}

} // namespace th
