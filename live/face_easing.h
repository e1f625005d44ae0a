#pragma once

// What the avatar does when the tracker loses the face: it holds the last good
// face and eases it to neutral, and when the face is found again it eases from
// neutral back to the live values, so neither a loss nor a recovery is a jump.
// Works on any vector with a neutral value (b_s, whose neutral is 0 (the mean
// shape), blendshape weights, the head's angle). The blend weight w goes
// linearly from 1 to 0 (lost) or 0 to 1 (found) at the configured rates, and the
// output is neutral + s(w) (source - neutral) with s the smoothstep, the source
// being the live values while the face is found and the last found ones while
// it is lost.

#include <span>
#include <vector>

namespace th {

struct FaceEasingOptions {
	double easeOutSeconds = 0.5; // a lost face to neutral
	double easeInSeconds = 0.25; // neutral to a found face
};

class FaceEasing
{
public:
	// Starts at neutral, as if the face had been lost for long.
	FaceEasing(std::span<const double> neutral, const FaceEasingOptions &options = {});

	// Eases `values` (the tracker's, meaningful only when `found`) in place, at
	// `seconds`. False, with `values` untouched, when their size is not the
	// neutral's. Allocates nothing.
	bool update(std::span<double> values, bool found, double seconds);

	// 1: the live face; 0: neutral.
	double weight() const { return weight_; }

private:
	FaceEasingOptions options_;
	std::vector<double> neutral_;
	std::vector<double> held_; // the last found values
	double weight_ = 0;
	double lastSeconds_ = 0;
	bool started_ = false;
	bool haveHeld_ = false;
};

} // namespace th
