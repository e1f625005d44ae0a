#include "live/face_easing.h"

#include <algorithm>

namespace th {

FaceEasing::FaceEasing(std::span<const double> neutral, const FaceEasingOptions &options)
        : options_(options), neutral_(neutral.begin(), neutral.end()), held_(neutral_)
{}

bool FaceEasing::update(std::span<double> values, bool found, double seconds)
{
	if (values.size() != neutral_.size())
		return false;
	const double dt = started_ ? std::max(0.0, seconds - lastSeconds_) : 0.0;
	started_ = true;
	lastSeconds_ = seconds;
	// A zero duration means at once.
	auto step = [dt](double duration) { return duration > 0.0 ? dt / duration : 1.0; };
	if (found) {
		weight_ = std::min(1.0, weight_ + step(options_.easeInSeconds));
		std::copy(values.begin(), values.end(), held_.begin());
		haveHeld_ = true;
	} else {
		weight_ = std::max(0.0, weight_ - step(options_.easeOutSeconds));
	}
	// Rounding in the steps must not leave the face a hair off either end.
	if (weight_ < 1e-9)
		weight_ = 0.0;
	else if (weight_ > 1.0 - 1e-9)
		weight_ = 1.0;
	const double s = weight_ * weight_ * (3.0 - 2.0 * weight_);
	for (size_t i = 0; i < values.size(); ++i) {
		const double source = haveHeld_ ? held_[i] : neutral_[i];
		values[i] = neutral_[i] + s * (source - neutral_[i]);
	}
	return true;
}

} // namespace th
