#pragma once

// dlib's generic 68-point shape predictor (Kazemi and Sullivan's regression
// trees, iBUG 300-W markup, shipped by Debian's libdlib-data). It proposes the
// landmarks of frames picked for labelling, for a person to correct, and it is one
// of the tracker's baselines.

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "platform/error.h"
#include "platform/file.h"
#include "tracking/face_detector.h"

namespace th {

// Where Debian installs the model.
inline constexpr const char *kDlibPredictorPath =
        "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

class LandmarkPredictor
{
public:
	static Result<std::unique_ptr<LandmarkPredictor>>
	load(const fs::path &path = kDlibPredictorPath);
	~LandmarkPredictor();

	int numPoints() const;
	// The 68 iBUG points of the face in `box` (x0, y0, ...; image pixels).
	ShapeVector predict(const cv::Mat &image, const FaceBox &box);

private:
	LandmarkPredictor();
	struct Impl;
	std::unique_ptr<Impl> impl_;
};

// A face box around a shape's points (for restarting a predictor from the previous frame).
FaceBox boxAroundShape(const ShapeVector &shape);

} // namespace th
