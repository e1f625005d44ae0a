#pragma once

// The One Euro filter of Casiez, Roussel and Vogel (CHI 2012) over a vector: a
// first-order low-pass whose cutoff rises with the signal's speed, so a still
// face is steady (low cutoff, little jitter) and a moving one follows closely
// (high cutoff, little lag). Every component is filtered independently with the
// same parameters; filter pose and shape parameters with separate instances,
// since beta is in the signal's own units. The latency cost is in docs/live.md.

#include <cstddef>
#include <span>
#include <vector>

namespace th {

struct OneEuroParams {
	double minCutoff = 1.0; // Hz: the cutoff of a still signal (lower: steadier, more lag)
	double beta = 0.0;      // cutoff increase per unit/s of speed (higher: less lag moving)
	double dCutoff = 1.0;   // Hz: the low-pass on the speed estimate
};

class OneEuroFilter
{
public:
	// Storage for `dimensions` components is allocated here, never in filter().
	OneEuroFilter(size_t dimensions, const OneEuroParams &params);

	size_t dimensions() const { return x_.size(); }
	const OneEuroParams &params() const { return params_; }

	// Filters `values` (dimensions() of them) in place, sampled at `seconds`. The
	// first sample after construction or reset() passes unchanged; a sample not
	// later than the previous one returns the previous output. A size mismatch
	// leaves `values` untouched and returns false.
	bool filter(std::span<double> values, double seconds);

	// Forget the history (a lost face, a new take).
	void reset() { primed_ = false; }

private:
	OneEuroParams params_;
	std::vector<double> x_;  // filtered values
	std::vector<double> dx_; // filtered speeds
	double lastSeconds_ = 0;
	bool primed_ = false;
};

} // namespace th
