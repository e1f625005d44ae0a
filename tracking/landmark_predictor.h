#pragma once

// dlib's generic 68-point shape predictor (Kazemi and Sullivan's regression
// trees, iBUG 300-W markup, shipped by Debian's libdlib-data). It proposes the
// landmarks of frames picked for labelling, for a person to correct, and it is one
// of the tracker's baselines.

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "platform/error.h"
#include "platform/file.h"
#include "tracking/face_detector.h"
#include "tracking/markup_mapping.h"

namespace th {

// Where Debian installs the model.
inline constexpr const char *kDlibPredictorPath =
        "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

class LandmarkPredictor
{
public:
	static Result<std::unique_ptr<LandmarkPredictor>>
	load(const fs::path &path = kDlibPredictorPath);
	// The one at kDlibPredictorPath, loaded at the first call (it is 100 MB
	// and takes about half a second) and kept for the rest of the process.
	static Result<std::shared_ptr<const LandmarkPredictor>> shared();
	~LandmarkPredictor();

	int numPoints() const;
	// The 68 iBUG points of the face in `box` (x0, y0, ...; image pixels).
	// Thread-safe: dlib's predictor is const, and a colour frame's grey copy is
	// the call's own.
	ShapeVector predict(const cv::Mat &image, const FaceBox &box) const;

private:
	LandmarkPredictor();
	struct Impl;
	std::unique_ptr<Impl> impl_;
};

// The mapping from the predictor's points to the markup of `shapes`: the
// predictor run on each image in the detector's box that holds the labelled
// face's centroid (as the tracker will run it). NotFound when the detector finds
// fewer than 3 of the faces.
Result<MarkupMapping> learnPredictorMapping(FaceDetector &detector,
                                            const LandmarkPredictor &predictor,
                                            const std::vector<cv::Mat> &images,
                                            const std::vector<ShapeVector> &shapes);

// A face box around a shape's points (for restarting a predictor from the previous frame).
FaceBox boxAroundShape(const ShapeVector &shape);

} // namespace th
