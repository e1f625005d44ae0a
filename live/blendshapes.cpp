#include "live/blendshapes.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "tracking/ibug68.h"

namespace th {

namespace {

// A measure's scale is twice its standard deviation over the training shapes,
// but never below this (inter-ocular distances): a part of the face that never
// moved while the model was trained (brows, often) must not turn noise into
// full-scale expressions.
constexpr double kMinScale = 0.03;

// Where jawOpen starts and how far it reaches, in standard deviations of the jaw
// drop about the mean shape: the mean of speech is a half-open jaw, and the
// closed jaw is about one and a half deviations below it.
constexpr double kJawRestSd = 1.5;
constexpr double kJawRangeSd = 4.5;

std::span<const double> asSpan(const ShapeVector &v)
{
	return { v.data(), static_cast<size_t>(v.size()) };
}

float clamp01(double v)
{
	return static_cast<float>(std::clamp(v, 0.0, 1.0));
}

} // namespace

const char *blendshapeName(Blendshape shape)
{
	switch (shape) {
	case Blendshape::JawOpen:
		return "jawOpen";
	case Blendshape::MouthClose:
		return "mouthClose";
	case Blendshape::MouthFunnel:
		return "mouthFunnel";
	case Blendshape::MouthPucker:
		return "mouthPucker";
	case Blendshape::MouthSmileLeft:
		return "mouthSmileLeft";
	case Blendshape::MouthSmileRight:
		return "mouthSmileRight";
	case Blendshape::MouthStretchLeft:
		return "mouthStretchLeft";
	case Blendshape::MouthStretchRight:
		return "mouthStretchRight";
	case Blendshape::MouthPressLeft:
		return "mouthPressLeft";
	case Blendshape::MouthPressRight:
		return "mouthPressRight";
	case Blendshape::EyeBlinkLeft:
		return "eyeBlinkLeft";
	case Blendshape::EyeBlinkRight:
		return "eyeBlinkRight";
	case Blendshape::BrowInnerUp:
		return "browInnerUp";
	case Blendshape::BrowDownLeft:
		return "browDownLeft";
	case Blendshape::BrowDownRight:
		return "browDownRight";
	case Blendshape::Count:
		break;
	}
	return "?";
}

bool BlendshapeEstimator::measure(std::span<const double> s, Measures &m)
{
	// The face frame: origin between the outer eye corners, x towards the
	// image-right corner (45), y perpendicular (down the face), unit length the
	// inter-ocular distance.
	const double ox = 0.5 * (s[2 * 36] + s[2 * 45]);
	const double oy = 0.5 * (s[2 * 36 + 1] + s[2 * 45 + 1]);
	double ex = s[2 * 45] - s[2 * 36];
	double ey = s[2 * 45 + 1] - s[2 * 36 + 1];
	const double iod = std::hypot(ex, ey);
	if (!(iod > 0.0) || !std::isfinite(iod))
		return false;
	ex /= iod;
	ey /= iod;
	auto u = [&](int i) { return ((s[2 * i] - ox) * ex + (s[2 * i + 1] - oy) * ey) / iod; };
	auto v = [&](int i) { return (-(s[2 * i] - ox) * ey + (s[2 * i + 1] - oy) * ex) / iod; };

	m[JawDrop] = v(8) - v(33);
	m[LipGap] = ((v(66) - v(62)) + (v(67) - v(61)) + (v(65) - v(63))) / 3.0;
	m[MouthWidth] = u(54) - u(48);
	m[CornerLowLeft] = v(54) - v(33);
	m[CornerLowRight] = v(48) - v(33);
	m[CornerOutLeft] = u(54) - u(33);
	m[CornerOutRight] = u(33) - u(48);
	m[LipThickLeft] = (v(63) - v(52)) + (v(56) - v(65));
	m[LipThickRight] = (v(61) - v(50)) + (v(58) - v(67));
	m[EyeGapLeft] = 0.5 * ((v(47) - v(43)) + (v(46) - v(44)));
	m[EyeGapRight] = 0.5 * ((v(41) - v(37)) + (v(40) - v(38)));
	m[BrowInnerHeight] = 0.5 * ((v(39) - v(21)) + (v(42) - v(22)));
	auto browAbove = [&](int brow0, int lid0, int lid1) {
		double b = 0.0;
		for (int i = brow0; i < brow0 + 5; ++i)
			b += v(i);
		return 0.5 * (v(lid0) + v(lid1)) - b / 5.0;
	};
	m[BrowHeightLeft] = browAbove(22, 43, 44);
	m[BrowHeightRight] = browAbove(17, 37, 38);
	return true;
}

Result<BlendshapeEstimator> BlendshapeEstimator::fromShapeModel(const ShapeModel &model)
{
	if (model.numPoints() != ibug68::kNumPoints)
		return Error(ErrorCode::InvalidArgument,
		             "blendshapes need the 68-point iBUG markup; the shape model has " +
		                     std::to_string(model.numPoints()) + " points");
	Measures neutral{};
	if (!measure(asSpan(model.mean()), neutral))
		return Error(ErrorCode::InvalidArgument,
		             "the shape model's mean shape has coinciding eye corners");
	// Each measure's spread over the training shapes, to first order: the
	// change along each mode at one standard deviation, summed in quadrature.
	Measures variance{};
	for (int k = 0; k < model.numParams(); ++k) {
		const double sd = std::sqrt(std::max(0.0, model.variances()[k]));
		const ShapeVector plus = model.mean() + sd * model.components().col(k);
		const ShapeVector minus = model.mean() - sd * model.components().col(k);
		Measures mp{}, mm{};
		if (!measure(asSpan(plus), mp) || !measure(asSpan(minus), mm))
			continue;
		for (int i = 0; i < MeasureCount; ++i) {
			const double d =
			        0.5 * (mp[static_cast<size_t>(i)] - mm[static_cast<size_t>(i)]);
			variance[static_cast<size_t>(i)] += d * d;
		}
	}
	Measures scale{};
	for (size_t i = 0; i < scale.size(); ++i)
		scale[i] = std::max(2.0 * std::sqrt(variance[i]), kMinScale);
	return BlendshapeEstimator(neutral, scale);
}

BlendshapeEstimator::BlendshapeEstimator(const Measures &neutral, const Measures &scale)
        : neutral_(neutral), scale_(scale)
{
	for (double &s : scale_)
		s = std::max(s, 1e-9);
}

Status BlendshapeEstimator::estimate(std::span<const double> shape, BlendshapeWeights &out) const
{
	if (shape.size() != 2 * ibug68::kNumPoints)
		return Error(ErrorCode::InvalidArgument, "blendshapes need a 68-point shape, got " +
		                                                 std::to_string(shape.size() / 2) +
		                                                 " points");
	Measures m{};
	if (!measure(shape, m))
		return Error(ErrorCode::InvalidArgument, "blendshapes: the eye corners coincide");
	const Measures &n = neutral_;
	const Measures &sc = scale_;
	// A deviation from the neutral face in units of the measure's scale.
	auto up = [&](Measure i) { return (m[i] - n[i]) / sc[i]; };
	auto down = [&](Measure i) { return (n[i] - m[i]) / sc[i]; };

	BlendshapeWeights w;
	const double sdJaw = 0.5 * sc[JawDrop];
	const double jawOpen = std::clamp(
	        (m[JawDrop] - (n[JawDrop] - kJawRestSd * sdJaw)) / (kJawRangeSd * sdJaw), 0.0, 1.0);
	w[Blendshape::JawOpen] = static_cast<float>(jawOpen);
	// The lips' opening has a natural zero (they touch); full at the widest
	// opening the model expects (mean plus two deviations).
	const double lipsOpen =
	        std::clamp(m[LipGap] / std::max(n[LipGap] + sc[LipGap], 1e-9), 0.0, 1.0);
	w[Blendshape::MouthClose] = clamp01(jawOpen - lipsOpen);
	// A narrower mouth than neutral is rounding: funnel when the lips are apart,
	// pucker when they are together.
	const double narrow = std::clamp(down(MouthWidth), 0.0, 1.0);
	w[Blendshape::MouthFunnel] = clamp01(narrow * lipsOpen);
	w[Blendshape::MouthPucker] = clamp01(narrow * (1.0 - lipsOpen));
	w[Blendshape::MouthSmileLeft] = clamp01(down(CornerLowLeft));
	w[Blendshape::MouthSmileRight] = clamp01(down(CornerLowRight));
	w[Blendshape::MouthStretchLeft] = clamp01(up(CornerOutLeft));
	w[Blendshape::MouthStretchRight] = clamp01(up(CornerOutRight));
	w[Blendshape::MouthPressLeft] = clamp01(down(LipThickLeft));
	w[Blendshape::MouthPressRight] = clamp01(down(LipThickRight));
	// The lids' gap has a natural zero too: the blink is the share of the
	// neutral gap that has closed.
	auto blink = [&](Measure i) { return n[i] > 0.0 ? 1.0 - m[i] / n[i] : 0.0; };
	w[Blendshape::EyeBlinkLeft] = clamp01(blink(EyeGapLeft));
	w[Blendshape::EyeBlinkRight] = clamp01(blink(EyeGapRight));
	w[Blendshape::BrowInnerUp] = clamp01(up(BrowInnerHeight));
	w[Blendshape::BrowDownLeft] = clamp01(down(BrowHeightLeft));
	w[Blendshape::BrowDownRight] = clamp01(down(BrowHeightRight));
	out = w;
	return Status::success();
}

} // namespace th
