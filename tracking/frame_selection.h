#pragma once

// Choosing the ~30 frames to label (Section 3: "30 images are selected for hand
// labelling covering a broad range of the mouth shapes"): greedy farthest-point
// (k-centre) selection in a low-dimensional description of each frame, so that the
// set spans the variation instead of sampling its most common states.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "tracking/face_detector.h"

namespace th {

// A compact appearance descriptor of a frame: the grey image, blurred and reduced
// to `width` x `height`, zero-mean and unit-norm (lighting-insensitive).
Eigen::VectorXf frameDescriptor(const cv::Mat &bgr, int width = 32, int height = 24);

// `features`: one row per frame. Projects onto the leading principal components,
// then picks `count` rows by farthest-point sampling, starting from the frame
// nearest the mean. Returns row indices in ascending order.
std::vector<int> selectCoveringFrames(const Eigen::MatrixXf &features, int count,
                                      int components = 10);

// The frames to label, chosen to cover the face's appearance rather than the
// whole picture's: in a webcam clip, zoom, hands and lighting change the frame far
// more than the mouth does. Each frame is described by the region of the detector's
// best face box (widened by a fifth); frames where no face is found are left out,
// as they could not get a landmark proposal either. With fewer faces than asked for
// (or no detector), the whole frames are used.
class CoveringFrameSelector
{
public:
	// Borrows `detector`, which may be null.
	explicit CoveringFrameSelector(FaceDetector *detector) : detector_(detector) {}

	// Frames in order; they are not kept.
	void add(const cv::Mat &bgr);
	// Indices (in order of add) of `count` frames.
	std::vector<int> select(int count) const;

	int frames() const { return static_cast<int>(whole_.size()); }
	int facesFound() const { return static_cast<int>(faceFrames_.size()); }

private:
	FaceDetector *detector_;
	std::vector<Eigen::VectorXf> whole_, face_;
	std::vector<int> faceFrames_;
};

} // namespace th
