#pragma once

// The last step of Section 5: the synthesised parameters applied to the model.
// "The synthesiser itself outputs a sequence of 2D landmarks and a sequence of
// shape-normalised images. The final synthesised image frames are created by
// warping the shape-normalised images to the corresponding landmarks."
//
// Pose is not synthesised (Section 5.1: it is independent of the synthesis
// parameters); the face is placed with one pose for the whole sequence, by
// default the codebook's mean pose, i.e. where the talker's face sat on camera.

#include <vector>

#include <opencv2/core.hpp>

#include "platform/error.h"
#include "platform/landmarks_csv.h"
#include "synth/codebook.h"
#include "synth/synthesiser.h"
#include "tracking/face_model.h"

namespace th {

class SynthesisedFace
{
public:
	// Refuses (InvalidArgument) a model other than the one the codebook was made
	// with (fingerprint), or one whose t_s / t_a differ from the codebook's.
	static Result<SynthesisedFace> create(const FaceModel &model, const Codebook &codebook);

	const FaceModel &model() const { return model_; }
	const SimilarityTransform &pose() const { return pose_; }
	void setPose(const SimilarityTransform &pose) { pose_ = pose; }

	// Landmarks of frame `frame` of `s` (image pixels, origin top left, under
	// pose()), into `out` (resized to 2N once; allocation-free after that).
	void landmarks(const Synthesis &s, size_t frame, ShapeVector &out);
	// Every frame's landmarks (frame numbers 0, 1, ...).
	LandmarkTable landmarks(const Synthesis &s);

	// The shape-normalised RGB image of frame `frame` (the model's reference
	// frame, CV_8UC3, black outside the face).
	void shapeNormalisedImage(const Synthesis &s, size_t frame, cv::Mat &out);

	// The full frame: `background` (CV_8UC3; its size is the frame's) copied into
	// `out`, then the shape-normalised image warped onto the landmarks.
	void frame(const Synthesis &s, size_t frame, const cv::Mat &background, cv::Mat &out);

private:
	SynthesisedFace(const FaceModel &model, const SimilarityTransform &pose);

	const FaceModel &model_;
	SimilarityTransform pose_;
	Eigen::VectorXd b_;  // one frame's b_s or b_a
	ShapeVector shape_;  // model frame
	ShapeVector points_; // image pixels
	cv::Mat reference_;  // shape-normalised image
	std::vector<float> scratch_;
};

} // namespace th
