#include "tracking/piecewise_affine_warp.h"

#include <algorithm>
#include <cmath>

namespace th {

namespace {

// Barycentric coordinates of p in triangle (a, b, c); false when degenerate.
bool barycentric(double px, double py, double ax, double ay, double bx, double by, double cx,
                 double cy, double &l0, double &l1, double &l2)
{
	const double det = (by - cy) * (ax - cx) + (cx - bx) * (ay - cy);
	if (std::abs(det) < 1e-12)
		return false;
	l0 = ((by - cy) * (px - cx) + (cx - bx) * (py - cy)) / det;
	l1 = ((cy - ay) * (px - cx) + (ax - cx) * (py - cy)) / det;
	l2 = 1 - l0 - l1;
	return true;
}

// Bilinear sample with clamping at the border.
template <typename T, int C>
inline void sample(const cv::Mat &img, float x, float y, float *out)
{
	const int w = img.cols, h = img.rows;
	// std::max(0, NaN) is 0 where std::clamp(NaN, ...) is NaN, whose cast to int
	// below would index anywhere: a diverged fit must not read out of the image.
	x = std::min(std::max(0.0f, x), static_cast<float>(w - 1));
	y = std::min(std::max(0.0f, y), static_cast<float>(h - 1));
	const int x0 = std::min(static_cast<int>(x), w - 2 < 0 ? 0 : w - 2);
	const int y0 = std::min(static_cast<int>(y), h - 2 < 0 ? 0 : h - 2);
	const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
	const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
	const T *r0 = img.ptr<T>(y0), *r1 = img.ptr<T>(y1);
	for (int c = 0; c < C; ++c) {
		const float a = static_cast<float>(r0[x0 * C + c]),
		            b = static_cast<float>(r0[x1 * C + c]);
		const float d = static_cast<float>(r1[x0 * C + c]),
		            e = static_cast<float>(r1[x1 * C + c]);
		const float top = a + fx * (b - a), bottom = d + fx * (e - d);
		out[c] = top + fy * (bottom - top);
	}
}

} // namespace

Result<PiecewiseAffineWarp> PiecewiseAffineWarp::create(const ShapeVector &reference,
                                                        const Triangulation &triangulation,
                                                        int margin)
{
	const int n = static_cast<int>(reference.size() / 2);
	if (n < 3 || triangulation.size() == 0)
		return Error{ ErrorCode::InvalidArgument,
			      "a warp needs a shape and its triangles" };
	for (const Triangulation::Triangle &t : triangulation.triangles())
		for (int v : t)
			if (v < 0 || v >= n)
				return Error{ ErrorCode::InvalidArgument,
					      "the triangulation does not fit the shape" };

	PiecewiseAffineWarp w;
	double minX = reference[0], minY = reference[1], maxX = minX, maxY = minY;
	for (int i = 0; i < n; ++i) {
		minX = std::min(minX, reference[2 * i]);
		maxX = std::max(maxX, reference[2 * i]);
		minY = std::min(minY, reference[2 * i + 1]);
		maxY = std::max(maxY, reference[2 * i + 1]);
	}
	// Shift so that the frame starts at 0 with the margin.
	w.reference_ = reference;
	for (int i = 0; i < n; ++i) {
		w.reference_[2 * i] += margin - minX;
		w.reference_[2 * i + 1] += margin - minY;
	}
	w.size_ = cv::Size(static_cast<int>(std::ceil(maxX - minX)) + 2 * margin + 1,
	                   static_cast<int>(std::ceil(maxY - minY)) + 2 * margin + 1);
	if (w.size_.width > 4096 || w.size_.height > 4096)
		return Error{ ErrorCode::InvalidArgument,
			      "the reference frame is larger than 4096 pixels" };
	w.triangulation_ = triangulation;
	w.mask_ = cv::Mat::zeros(w.size_, CV_8UC1);

	const ShapeVector &r = w.reference_;
	for (int y = 0; y < w.size_.height; ++y) {
		for (int x = 0; x < w.size_.width; ++x) {
			int ti = 0;
			for (const Triangulation::Triangle &t : triangulation.triangles()) {
				double l0, l1, l2;
				const bool ok = barycentric(
				        x, y, r[2 * t[0]], r[2 * t[0] + 1], r[2 * t[1]],
				        r[2 * t[1] + 1], r[2 * t[2]], r[2 * t[2] + 1], l0, l1, l2);
				constexpr double eps = -1e-9;
				if (ok && l0 >= eps && l1 >= eps && l2 >= eps) {
					w.px_.push_back(x);
					w.py_.push_back(y);
					w.tri_.push_back(ti);
					w.v0_.push_back(t[0]);
					w.v1_.push_back(t[1]);
					w.v2_.push_back(t[2]);
					w.w0_.push_back(static_cast<float>(l0));
					w.w1_.push_back(static_cast<float>(l1));
					w.w2_.push_back(static_cast<float>(l2));
					w.mask_.at<uint8_t>(y, x) = 255;
					break;
				}
				++ti;
			}
		}
	}
	if (w.px_.empty())
		return Error{ ErrorCode::InvalidArgument, "the reference shape covers no pixels" };
	return w;
}

void PiecewiseAffineWarp::warpToReference(const cv::Mat &image, const ShapeVector &shape,
                                          float *out) const
{
	const double *s = shape.data();
	const size_t n = px_.size();
	const int type = image.type();
	for (size_t i = 0; i < n; ++i) {
		const int a = v0_[i], b = v1_[i], c = v2_[i];
		const float l0 = w0_[i], l1 = w1_[i], l2 = w2_[i];
		const float x = l0 * static_cast<float>(s[2 * a]) +
		                l1 * static_cast<float>(s[2 * b]) +
		                l2 * static_cast<float>(s[2 * c]);
		const float y = l0 * static_cast<float>(s[2 * a + 1]) +
		                l1 * static_cast<float>(s[2 * b + 1]) +
		                l2 * static_cast<float>(s[2 * c + 1]);
		switch (type) {
		case CV_32FC1:
			sample<float, 1>(image, x, y, out + i);
			break;
		case CV_8UC1:
			sample<uint8_t, 1>(image, x, y, out + i);
			break;
		case CV_8UC3:
			sample<uint8_t, 3>(image, x, y, out + 3 * i);
			break;
		default:
			CV_Error(cv::Error::StsUnsupportedFormat,
			         "warpToReference: unsupported image type");
		}
	}
}

void PiecewiseAffineWarp::warpFromReference(const cv::Mat &reference, const ShapeVector &shape,
                                            cv::Mat &out) const
{
	if (!shape.allFinite())
		return; // nowhere to draw (and the pixel bounds below would be undefined)
	const ShapeVector &r = reference_;
	const int channels = reference.channels();
	float value[4];
	for (const Triangulation::Triangle &t : triangulation_.triangles()) {
		const double ax = shape[2 * t[0]], ay = shape[2 * t[0] + 1];
		const double bx = shape[2 * t[1]], by = shape[2 * t[1] + 1];
		const double cx = shape[2 * t[2]], cy = shape[2 * t[2] + 1];
		const int x0 = std::max(0, static_cast<int>(std::floor(std::min({ ax, bx, cx }))));
		const int x1 = std::min(out.cols - 1,
		                        static_cast<int>(std::ceil(std::max({ ax, bx, cx }))));
		const int y0 = std::max(0, static_cast<int>(std::floor(std::min({ ay, by, cy }))));
		const int y1 = std::min(out.rows - 1,
		                        static_cast<int>(std::ceil(std::max({ ay, by, cy }))));
		for (int y = y0; y <= y1; ++y) {
			for (int x = x0; x <= x1; ++x) {
				double l0, l1, l2;
				if (!barycentric(x, y, ax, ay, bx, by, cx, cy, l0, l1, l2))
					continue;
				// Half-open edges would be exact; a small tolerance closes the
				// cracks between neighbouring triangles at no visible cost.
				constexpr double eps = -1e-6;
				if (l0 < eps || l1 < eps || l2 < eps)
					continue;
				const float sx = static_cast<float>(
				        l0 * r[2 * t[0]] + l1 * r[2 * t[1]] + l2 * r[2 * t[2]]);
				const float sy = static_cast<float>(l0 * r[2 * t[0] + 1] +
				                                    l1 * r[2 * t[1] + 1] +
				                                    l2 * r[2 * t[2] + 1]);
				if (channels == 3) {
					sample<uint8_t, 3>(reference, sx, sy, value);
					uint8_t *o = out.ptr<uint8_t>(y) + 3 * x;
					for (int c = 0; c < 3; ++c)
						o[c] = cv::saturate_cast<uint8_t>(value[c]);
				} else {
					sample<float, 1>(reference, sx, sy, value);
					out.at<float>(y, x) = value[0];
				}
			}
		}
	}
}

void PiecewiseAffineWarp::toImage(const float *values, int channels, cv::Mat &out,
                                  float background) const
{
	if (channels == 3) {
		out.create(size_, CV_8UC3);
		out.setTo(cv::Scalar::all(background));
		for (size_t i = 0; i < px_.size(); ++i) {
			uint8_t *o = out.ptr<uint8_t>(py_[i]) + 3 * px_[i];
			for (int c = 0; c < 3; ++c)
				o[c] = cv::saturate_cast<uint8_t>(
				        values[3 * i + static_cast<size_t>(c)]);
		}
	} else {
		out.create(size_, CV_32FC1);
		out.setTo(cv::Scalar::all(background));
		for (size_t i = 0; i < px_.size(); ++i)
			out.at<float>(py_[i], px_[i]) = values[i];
	}
}

} // namespace th
