#pragma once

// From one landmark markup to another: dlib's generic 68 iBUG points to the
// model's own markup (FGNET's 68, or any other a person labelled), so that the
// generic predictor can start the tracker where the model's detector prior
// alone would not. Each model point is an affine combination of its nearest
// predictor points, Σ_k w_k p_k with Σ_k w_k = 1, learned by least squares over
// the training frames (the predictor run on each, the labels as the truth).
// Affine weights commute with any similarity of the face, so one mapping serves
// every pose and scale; and a model on the iBUG markup gets weights near
// (1, 0, ...), which also take out the predictor's bias on this person.

#include <array>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "platform/error.h"
#include "tracking/similarity_transform.h"

namespace th {

class MarkupMapping
{
public:
	static constexpr int kNeighbours = 4;

	MarkupMapping() = default;

	// `predicted[i]` and `truth[i]` are the same face, in the two markups.
	// Needs at least 3 frames; errors name the mismatch.
	static Result<MarkupMapping> learn(const std::vector<ShapeVector> &predicted,
	                                   const std::vector<ShapeVector> &truth);

	int sourcePoints() const { return sourcePoints_; }
	int targetPoints() const { return static_cast<int>(points_.size()); }
	int frames() const { return frames_; }

	// The model's points from the predictor's (sourcePoints() of them); a
	// shape of another size gives an empty shape.
	ShapeVector apply(const ShapeVector &predicted) const;

	// For the model file; fromJson validates every index and weight.
	nlohmann::json toJson() const;
	static Result<MarkupMapping> fromJson(const nlohmann::json &j);

private:
	int sourcePoints_ = 0;
	int frames_ = 0;
	std::vector<std::array<int, kNeighbours>> points_;     // per model point
	std::vector<std::array<double, kNeighbours>> weights_; // summing to 1
};

} // namespace th
