#pragma once

// The dynamic texture map of Section 5.1: each frame's shape-normalised image
// (the appearance model's reference frame, CV_8UC3 BGR, black outside the face
// mask) becomes the texture of the avatar's face.
//
// Outside the mask the image is black, and bilinear filtering at the face's
// edge (and triangles whose texture coordinates reach a little past the mask)
// would pull that black into the face. So the face is padded outward: every
// pixel outside the mask within `margin` pixels takes the colour of its
// nearest inside pixel. The nearest pixels are found once, from the mask
// (cv::distanceTransform with labels); per frame it is one gather, with no
// allocation.

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "platform/error.h"
#include "render/gl_objects.h"

namespace th {

// The CPU half, free of OpenGL: the gather table of the padding.
class MaskPadding
{
public:
	MaskPadding() = default;

	// `mask`: CV_8UC1, non-zero inside the face, at least one pixel inside.
	// `margin`: pixels outside the mask to fill, >= 0.
	static Result<MaskPadding> create(const cv::Mat &mask, int margin);

	// `bgr` (CV_8UC3, the mask's size) to `rgba` (CV_8UC4, allocated when it
	// is not of that size and type already), padded. Alpha is 255.
	void apply(const cv::Mat &bgr, cv::Mat &rgba) const;

	cv::Size size() const { return size_; }
	int margin() const { return margin_; }
	// Pixels filled per frame.
	size_t paddedPixels() const { return to_.size(); }

private:
	cv::Size size_;
	int margin_ = 0;
	// Pixel index (row-major) of each padded pixel and of its nearest inside pixel.
	std::vector<int32_t> to_;
	std::vector<int32_t> from_;
};

// The OpenGL half: an RGBA8 texture of the mask's size, allocated once, into
// which each frame is padded and uploaded. Needs the caller's GL context to be
// current when it is made, updated and destroyed.
class FaceTexture
{
public:
	// Errors as MaskPadding::create; Device when the texture cannot be made.
	static Result<std::unique_ptr<FaceTexture>> create(const cv::Mat &mask, int margin = 8);
	~FaceTexture();

	FaceTexture(const FaceTexture &) = delete;
	FaceTexture &operator=(const FaceTexture &) = delete;

	// Pads `bgr` (CV_8UC3, size()) and uploads it with glTexSubImage2D.
	// InvalidArgument for another size or type.
	Status update(const cv::Mat &bgr);

	// The GL texture name (GL_TEXTURE_2D, bilinear, clamped to the edge).
	unsigned texture() const { return texture_.get(); }
	cv::Size size() const { return padding_.size(); }
	const MaskPadding &padding() const { return padding_; }
	// The last image uploaded (RGBA, padded).
	const cv::Mat &staging() const { return staging_; }

private:
	FaceTexture() = default;

	MaskPadding padding_;
	cv::Mat staging_;
	GlTexture texture_;
};

} // namespace th
