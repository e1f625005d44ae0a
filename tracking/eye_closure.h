#pragma once

// The closing of the eyes, as a shape mode the training frames need not show.
//
// Section 3 trains the shape model on about 30 labelled frames. A blink is
// over in a few frames, so those frames may show none; the model then has no
// closed eyes, and tracks a blink with the lids open (6 px off on the
// synthetic talker, however well the fit does). Every face closes its eyes the
// same way, upper lid down to near the lower, so the mode is added from the
// markup rather than learned.

#include <optional>

#include "tracking/similarity_transform.h"

namespace th {

// Where the upper lid meets the lower one, as a share of the way down from
// the upper lid: the lower lid rises a little as the upper one falls.
inline constexpr double kEyeLidsMeet = 0.8;

// Whether `shape` (2N, image or model frame, y down) has iBUG 68 eyes at
// points 36-47: each a ring of corner, two upper lid points, corner, two lower
// lid points, the upper lids above the lower, the face's right eye (36-41) left
// of its left one, the brows above and the nose tip below. Other 68-point
// markups (FGNET's) put other points there.
bool hasIbug68Eyes(const ShapeVector &shape);

// The displacement that closes both eyes of `shape` (the same frame as it):
// each upper lid point moves kEyeLidsMeet of the way to the lower lid point
// facing it, which moves the rest. Nothing when `shape` has no iBUG 68 eyes.
std::optional<ShapeVector> eyeClosure(const ShapeVector &shape);

} // namespace th
