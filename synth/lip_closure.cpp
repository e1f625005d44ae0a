#include "synth/lip_closure.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "synth/speech/phone_set.h"
#include "tracking/ibug68.h"

namespace th {

double innerLipAperture(std::span<const double> xy)
{
	if (xy.size() != 2 * static_cast<size_t>(ibug68::kNumPoints))
		return std::numeric_limits<double>::quiet_NaN();
	double sum = 0;
	for (const auto &pair : ibug68::kInnerLipPairs) {
		const size_t u = 2 * static_cast<size_t>(pair[0]),
		             l = 2 * static_cast<size_t>(pair[1]);
		sum += std::hypot(xy[u] - xy[l], xy[u + 1] - xy[l + 1]);
	}
	return sum / 3.0;
}

std::vector<double> bilabialMinimumApertures(std::span<const Label> labels,
                                             std::span<const double> aperture, double fps)
{
	std::vector<double> out;
	const double nan = std::numeric_limits<double>::quiet_NaN();
	if (!(fps > 0))
		return out;
	const double half = 0.5 / fps;
	const auto frames = static_cast<int64_t>(aperture.size());
	for (const Label &l : labels) {
		const Result<Phone> phone = phoneFromName(l.name);
		if (!phone || !isBilabial(*phone))
			continue;
		// Frames f with f / fps in [start - half, end + half].
		const auto first = std::max<int64_t>(
		        0, static_cast<int64_t>(std::ceil((l.startSeconds() - half) * fps - 1e-9)));
		const auto last = std::min<int64_t>(
		        frames - 1,
		        static_cast<int64_t>(std::floor((l.endSeconds() + half) * fps + 1e-9)));
		double least = nan;
		for (int64_t f = first; f <= last; ++f) {
			const double a = aperture[static_cast<size_t>(f)];
			if (std::isfinite(a) && (std::isnan(least) || a < least))
				least = a;
		}
		out.push_back(least);
	}
	return out;
}

} // namespace th
