#include "tracking/eye_closure.h"

#include <algorithm>

#include "tracking/ibug68.h"

namespace th {

namespace {

// Each eye's corners and facing lid points, upper first, outer corner first
// in the image for the face's right eye.
struct EyeRing {
	int cornerLeft, cornerRight;
	int lids[2][2]; // (upper, lower), left to right in the image
};

constexpr EyeRing kEyes[2] = { { 36, 39, { { 37, 41 }, { 38, 40 } } },
	                       { 42, 45, { { 43, 47 }, { 44, 46 } } } };

constexpr int kBrowRight[2] = { 17, 21 }; // above the first eye
constexpr int kBrowLeft[2] = { 22, 26 };  // above the second
constexpr int kNoseTip = 30;

} // namespace

bool hasIbug68Eyes(const ShapeVector &s)
{
	if (s.size() != 2 * ibug68::kNumPoints || !s.allFinite())
		return false;
	auto x = [&](int p) { return s[2 * p]; };
	auto y = [&](int p) { return s[2 * p + 1]; };
	auto browY = [&](const int(&b)[2]) {
		double sum = 0;
		for (int p = b[0]; p <= b[1]; ++p)
			sum += y(p);
		return sum / (b[1] - b[0] + 1);
	};
	double right[2] = {}; // each eye's right corner x, for their order
	for (int e = 0; e < 2; ++e) {
		const EyeRing &r = kEyes[e];
		const auto &[a, b] = r.lids;
		if (!(x(r.cornerLeft) < std::min(x(a[0]), x(a[1])) && x(a[0]) < x(b[0]) &&
		      x(a[1]) < x(b[1]) && std::max(x(b[0]), x(b[1])) < x(r.cornerRight)))
			return false;
		if (!(y(a[0]) < y(a[1]) && y(b[0]) < y(b[1])))
			return false;
		const double brow = browY(e == 0 ? kBrowRight : kBrowLeft);
		if (!(brow < std::min(y(a[0]), y(b[0]))))
			return false;
		if (!(y(kNoseTip) > std::max(y(a[1]), y(b[1]))))
			return false;
		right[e] = x(r.cornerRight);
	}
	return right[0] < x(kEyes[1].cornerLeft);
}

std::optional<ShapeVector> eyeClosure(const ShapeVector &shape)
{
	if (!hasIbug68Eyes(shape))
		return std::nullopt;
	ShapeVector d = ShapeVector::Zero(shape.size());
	for (const EyeRing &r : kEyes)
		for (const auto &[upper, lower] : r.lids)
			for (int c = 0; c < 2; ++c) {
				const double gap = shape[2 * lower + c] - shape[2 * upper + c];
				d[2 * upper + c] = kEyeLidsMeet * gap;
				d[2 * lower + c] = -(1 - kEyeLidsMeet) * gap;
			}
	return d;
}

} // namespace th
