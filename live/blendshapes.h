#pragma once

// ARKit-named blendshape coefficients (0..1) from a tracked 68-point iBUG face,
// for receivers that animate an avatar from them (VMC, ARKit-style rigs). Each
// coefficient is a geometric measure of the landmarks (a jaw drop, a lid gap, a
// corner's height...) in units of the inter-ocular distance, in a frame that the
// outer eye corners fix, so head pose does not enter. The measures are calibrated
// per speaker from the shape model: the mean shape is the neutral face and the
// spread of the training shapes (the model's modes and variances) sets each
// measure's scale. The mapping is documented in docs/live.md.
//
// "Left" and "Right" are the subject's own, as in ARKit: the subject's left is
// the image's right in an unmirrored camera image (iBUG points 42-47, 22-26, 54).

#include <array>
#include <span>

#include "platform/error.h"
#include "tracking/shape_model.h"

namespace th {

enum class Blendshape {
	JawOpen,
	MouthClose,
	MouthFunnel,
	MouthPucker,
	MouthSmileLeft,
	MouthSmileRight,
	MouthStretchLeft,
	MouthStretchRight,
	MouthPressLeft,
	MouthPressRight,
	EyeBlinkLeft,
	EyeBlinkRight,
	BrowInnerUp,
	BrowDownLeft,
	BrowDownRight,
	Count,
};

inline constexpr int kNumBlendshapes = static_cast<int>(Blendshape::Count);

// ARKit's name ("jawOpen", "eyeBlinkLeft", ...).
const char *blendshapeName(Blendshape shape);

struct BlendshapeWeights {
	std::array<float, kNumBlendshapes> value{};

	float &operator[](Blendshape s) { return value[static_cast<size_t>(s)]; }
	float operator[](Blendshape s) const { return value[static_cast<size_t>(s)]; }
};

class BlendshapeEstimator
{
public:
	// The geometric measures the coefficients are made from (docs/live.md).
	enum Measure {
		JawDrop,       // chin (8) below the nose tip (33)
		LipGap,        // inner lips apart: 62-66, 61-67, 63-65
		MouthWidth,    // outer corners 48-54
		CornerLowLeft, // a corner (54 left, 48 right) below the nose tip
		CornerLowRight,
		CornerOutLeft, // a corner out from the nose tip sideways
		CornerOutRight,
		LipThickLeft, // vermilion heights on that side (upper + lower)
		LipThickRight,
		EyeGapLeft, // upper to lower lid (43-47, 44-46 left; 37-41, 38-40 right)
		EyeGapRight,
		BrowInnerHeight, // inner brow ends (21, 22) above the inner eye corners
		BrowHeightLeft,  // a brow above its eye's upper lid
		BrowHeightRight,
		MeasureCount,
	};
	using Measures = std::array<double, MeasureCount>;

	// Calibrated on a 68-point shape model (InvalidArgument otherwise).
	static Result<BlendshapeEstimator> fromShapeModel(const ShapeModel &model);
	// Calibrated by hand: the neutral measures and each measure's scale (> 0).
	BlendshapeEstimator(const Measures &neutral, const Measures &scale);

	// Coefficients of a 68-point shape (x0, y0, ..., any similarity frame: image
	// pixels or the model frame). A shape of another size, or one whose outer eye
	// corners coincide, is InvalidArgument and leaves `out` unchanged. Allocates
	// nothing on success.
	Status estimate(std::span<const double> shape, BlendshapeWeights &out) const;
	Status estimate(const ShapeVector &shape, BlendshapeWeights &out) const
	{
		return estimate(
		        std::span<const double>(shape.data(), static_cast<size_t>(shape.size())),
		        out);
	}

	// The measures of a shape; false when its eye corners coincide.
	static bool measure(std::span<const double> shape, Measures &out);

	const Measures &neutral() const { return neutral_; }
	const Measures &scale() const { return scale_; }

private:
	Measures neutral_{};
	Measures scale_{};
};

} // namespace th
