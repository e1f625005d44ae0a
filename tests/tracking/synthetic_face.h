#pragma once

// A procedural "face" for the tracking tests: 22 landmarks from three articulation
// parameters and a similarity pose, and a colour image drawn from the same
// parameters with cv::fillPoly (skin, eyes, pupils, brows, nose, lips), blurred so
// that the fitter has gradients to follow. The image is drawn from the parameters,
// not warped from a template, so the models are tested against an independent
// renderer. Everything is deterministic.

#include <vector>

#include <opencv2/core.hpp>

#include "tracking/face_model.h"
#include "tracking/similarity_transform.h"

namespace th::test {

struct FaceParams {
	double mouthOpen = 0.5;  // 0 (closed) to 1
	double mouthWidth = 0;   // -1 to 1
	double brow = 0;         // -1 to 1 (raised)
	double scale = 24;       // pixels per face unit
	double angle = 0;        // radians
	double cx = 80, cy = 80; // centre of the face, pixels
	double gain = 1;         // lighting
};

inline constexpr int kFacePoints = 22;
inline constexpr int kImageSize = 160;

// The landmarks of the face drawn by renderFace(p) (2 * kFacePoints, pixels).
ShapeVector faceLandmarks(const FaceParams &p);

// A CV_8UC3 image of kImageSize x kImageSize.
cv::Mat renderFace(const FaceParams &p);

struct FaceSet {
	std::vector<FaceParams> params;
	std::vector<cv::Mat> images;
	std::vector<ShapeVector> shapes;
};

// `count` training variants spanning the articulation, pose and lighting ranges.
FaceSet trainingFaces(int count = 12);

// Options for the test model: every articulation mode kept (the shape space of
// the generator is exactly three-dimensional), two pyramid levels.
FaceModelOptions syntheticModelOptions();

// A model trained on trainingFaces() with syntheticModelOptions(), once per process.
const FaceModel &syntheticModel();

// A similarity about the centroid of `shape`: scale, rotation (degrees), then shift.
ShapeVector perturb(const ShapeVector &shape, double scale, double degrees, double dx, double dy);

// Root-mean-square distance between corresponding points.
double rmsPointError(const ShapeVector &a, const ShapeVector &b);

} // namespace th::test
