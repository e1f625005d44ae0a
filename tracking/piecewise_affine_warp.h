#pragma once

// The piecewise affine warp between an image shape and the reference frame (the
// mean shape laid out in pixels): Section 3's "warping the labelled images from
// the landmarks to the mean shape", and Section 5's warp of a shape-normalised
// image back onto synthesised landmarks.
//
// Each reference pixel's triangle is found once, and each triangle's map from
// reference coordinates to barycentric weights is kept, so that warping to the
// reference is a tight loop: per call, every triangle's affine map into the image
// (six numbers), then per pixel one affine transform of its position and a
// bilinear sample. Written by hand because OpenCV has no
// piecewise-affine warp (cv::warpAffine per triangle would resample whole images
// per triangle and cost two orders of magnitude more).

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "platform/error.h"
#include "tracking/similarity_transform.h"
#include "tracking/triangulation.h"

namespace th {

class PiecewiseAffineWarp
{
public:
	PiecewiseAffineWarp() = default;

	// `reference` is the mean shape in reference-frame pixels; the frame is the
	// bounding box of the shape plus `margin` pixels.
	static Result<PiecewiseAffineWarp>
	create(const ShapeVector &reference, const Triangulation &triangulation, int margin = 1);

	int numPixels() const { return static_cast<int>(px_.size()); }
	int numPoints() const { return static_cast<int>(reference_.size() / 2); }
	cv::Size size() const { return size_; }
	const ShapeVector &reference() const { return reference_; }
	const Triangulation &triangulation() const { return triangulation_; }

	// Reference-frame position and triangle of every pixel in the face region.
	const std::vector<int32_t> &pixelX() const { return px_; }
	const std::vector<int32_t> &pixelY() const { return py_; }
	const std::vector<int32_t> &pixelTriangle() const { return tri_; }
	// Mask of the face region (CV_8UC1, 255 inside).
	const cv::Mat &mask() const { return mask_; }

	// Sample `image` (CV_32FC1, CV_32FC2, CV_8UC1 or CV_8UC3) at every reference pixel, the
	// face being at `shape` in the image. `out` holds numPixels() * channels floats,
	// channels interleaved. Allocates nothing after the first call on a thread.
	// (An unsupported image type is a programming error: cv::Exception.)
	void warpToReference(const cv::Mat &image, const ShapeVector &shape, float *out) const;

	// The inverse: draw a reference-frame image (`reference`, size(), CV_8UC3 or
	// CV_32FC1) onto `out` (preallocated, same type) where the face lies at
	// `shape`; pixels outside the face are left as they were.
	void warpFromReference(const cv::Mat &reference, const ShapeVector &shape,
	                       cv::Mat &out) const;

	// A reference-frame image from a pixel vector (numPixels() * channels floats).
	void toImage(const float *values, int channels, cv::Mat &out, float background = 0) const;

private:
	ShapeVector reference_;
	Triangulation triangulation_;
	cv::Size size_;
	cv::Mat mask_;
	std::vector<int32_t> px_, py_, tri_;
	// Per triangle: reference (x, y) -> barycentric weights of its first two
	// vertices, l0 = m0 x + m1 y + m2 and l1 = m3 x + m4 y + m5 (l2 = 1 - l0 - l1).
	std::vector<std::array<double, 6>> toBarycentric_;
};

} // namespace th
