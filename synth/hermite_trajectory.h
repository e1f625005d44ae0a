#pragma once

// A continuous trajectory through face space (Section 4): a piecewise cubic
// Hermite curve through the frame samples of one take, one cubic per interval
// between two samples, in every dimension.
//
// The tangents are shape-preserving (Fritsch–Carlson, per dimension): the curve
// passes through every sample, is monotone wherever the samples are, and never
// goes beyond the range of the two samples of an interval. That is the point of
// the paper's choice of Hermite over natural cubic splines: a parameter that
// opens the mouth must not open it further than it opened on camera.
//
// Times are seconds on the take's audio clock (the clock of its phone labels).

#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "platform/error.h"

namespace th {

class HermiteTrajectory
{
public:
	// Row i is the sample at times[i]; rows are contiguous in memory, so evaluating
	// all dimensions at one time touches two adjacent rows.
	using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

	HermiteTrajectory() = default;

	// Fits the curve through `values` (samples x dims) at `times` (strictly
	// increasing, finite, one per row). InvalidArgument for fewer than one sample,
	// a size mismatch, non-finite values or times that do not increase. One sample
	// gives a constant curve; two give a straight line.
	static Result<HermiteTrajectory> fit(std::vector<double> times,
	                                     const Eigen::Ref<const Eigen::MatrixXd> &values);

	// Rebuilds a curve from stored nodes and tangents (e.g. a codebook file), with
	// the same checks as fit() plus finite tangents of the same size as the values.
	static Result<HermiteTrajectory> fromNodes(std::vector<double> times, Matrix values,
	                                           Matrix tangents);

	bool empty() const { return times_.empty(); }
	size_t nodes() const { return times_.size(); }
	int dims() const { return static_cast<int>(values_.cols()); }
	double startTime() const { return times_.empty() ? 0 : times_.front(); }
	double endTime() const { return times_.empty() ? 0 : times_.back(); }

	const std::vector<double> &times() const { return times_; }
	const Matrix &values() const { return values_; }     // nodes x dims
	const Matrix &tangents() const { return tangents_; } // nodes x dims, d value / d second

	// The curve at time t (clamped to [startTime, endTime]) into out[0 .. dims).
	// Does not allocate. `out` must hold dims() values.
	void evaluate(double t, std::span<double> out) const;
	// One dimension at time t (clamped).
	double evaluate(double t, int dim) const;
	// Allocating convenience.
	Eigen::VectorXd operator()(double t) const;

	// n equidistant samples over [t0, t1], both ends included (n = 1: t0 only),
	// into out (row-major, n x dims: out[i * dims + d]). Times outside the curve
	// are clamped; t1 < t0 samples backwards. Does not allocate.
	void sample(double t0, double t1, int n, std::span<double> out) const;
	// The same into an Eigen matrix of n = out.rows() rows and dims() columns.
	void sample(double t0, double t1, Eigen::Ref<Eigen::MatrixXd> out) const;

private:
	// The interval [times_[i], times_[i+1]] that holds t (already clamped).
	size_t interval(double t) const;
	// Weights of the two nodes of the interval of t and their tangents (at least
	// two nodes); the ends clamp to a node.
	struct Basis {
		Eigen::Index row = 0;
		double h00 = 0, h10 = 0, h01 = 0, h11 = 0;
	};
	Basis basis(double t) const;

	std::vector<double> times_;
	Matrix values_;
	Matrix tangents_;
};

} // namespace th
