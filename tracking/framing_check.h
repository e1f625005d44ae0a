#pragma once

// Whether the face sits well in the camera's frame, for the recorder's
// framing check: a face that drifts out of frame, or that the detector cannot
// find, ruins a take that the speaker cannot see is being ruined.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tracking/face_detector.h"

namespace th {

struct FramingOptions {
	// A face box closer than this to an edge (as a fraction of the frame's
	// width or height) is "at the edge": the chin or an eye is about to leave.
	double edgeMargin = 0.02;
};

// The warning for the best of `boxes` (detector order) in a frame of `size`;
// empty when the face is well inside.
std::string framingWarning(const std::vector<FaceBox> &boxes, cv::Size size,
                           const FramingOptions &options = {});

} // namespace th
