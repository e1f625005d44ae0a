#pragma once

// Whether synthesis closes the lips where the talker must: the bilabials /p b m/
// are made with the lips pressed together, and a mouth that never quite shuts on
// them is the first thing a viewer notices in visual speech. Measured on the inner
// lips of the iBUG 68-point markup (`eval synth`).

#include <span>
#include <vector>

#include "platform/htk_label.h"

namespace th {

// The mouth's aperture in one frame: the mean distance of the three facing
// inner-lip pairs (ibug68::kInnerLipPairs), in the units of `xy` (68 interleaved
// x, y). Zero when the lips meet.
double innerLipAperture(std::span<const double> xy);

// For every /p/, /b/ or /m/ of `labels`, the smallest aperture of the frames
// (frame f at f / fps) from half a frame before the phone's start to half a frame
// after its end, so that a phone shorter than a frame still has the frame nearest
// to it. NaN entries of `aperture` (frames without a value) are skipped; a phone
// with none left, or past the last frame, gives NaN. In the order of `labels`.
std::vector<double> bilabialMinimumApertures(std::span<const Label> labels,
                                             std::span<const double> aperture, double fps);

} // namespace th
