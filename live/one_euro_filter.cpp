#include "live/one_euro_filter.h"

#include <cmath>
#include <numbers>

namespace th {

namespace {

// Smoothing factor of an exponential low-pass with `cutoff` Hz at sample period dt.
double alpha(double cutoff, double dt)
{
	const double tau = 1.0 / (2.0 * std::numbers::pi * cutoff);
	return 1.0 / (1.0 + tau / dt);
}

} // namespace

OneEuroFilter::OneEuroFilter(size_t dimensions, const OneEuroParams &params)
        : params_(params), x_(dimensions, 0.0), dx_(dimensions, 0.0)
{}

bool OneEuroFilter::filter(std::span<double> values, double seconds)
{
	if (values.size() != x_.size())
		return false;
	if (!primed_) {
		for (size_t i = 0; i < values.size(); ++i) {
			x_[i] = values[i];
			dx_[i] = 0.0;
		}
		lastSeconds_ = seconds;
		primed_ = true;
		return true;
	}
	const double dt = seconds - lastSeconds_;
	if (!(dt > 0.0)) {
		for (size_t i = 0; i < values.size(); ++i)
			values[i] = x_[i];
		return true;
	}
	lastSeconds_ = seconds;
	const double aD = alpha(params_.dCutoff, dt);
	for (size_t i = 0; i < values.size(); ++i) {
		const double speed = (values[i] - x_[i]) / dt;
		dx_[i] += aD * (speed - dx_[i]);
		const double cutoff = params_.minCutoff + params_.beta * std::abs(dx_[i]);
		x_[i] += alpha(cutoff, dt) * (values[i] - x_[i]);
		values[i] = x_[i];
	}
	return true;
}

} // namespace th
