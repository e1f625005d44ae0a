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
	if (!reference.allFinite())
		return Error{ ErrorCode::InvalidArgument, "the reference shape is not finite" };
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
	if (maxX - minX > 4096 || maxY - minY > 4096)
		return Error{ ErrorCode::InvalidArgument,
			      "the reference frame is larger than 4096 pixels" };
	// Shift so that the frame starts at 0 with the margin.
	w.reference_ = reference;
	for (int i = 0; i < n; ++i) {
		w.reference_[2 * i] += margin - minX;
		w.reference_[2 * i + 1] += margin - minY;
	}
	w.size_ = cv::Size(static_cast<int>(std::ceil(maxX - minX)) + 2 * margin + 1,
	                   static_cast<int>(std::ceil(maxY - minY)) + 2 * margin + 1);
	w.triangulation_ = triangulation;
	w.mask_ = cv::Mat::zeros(w.size_, CV_8UC1);

	// Rasterise each triangle over its bounding box; a pixel on a shared edge
	// belongs to the first triangle that holds it.
	const ShapeVector &r = w.reference_;
	cv::Mat owner(w.size_, CV_32SC1, cv::Scalar(-1));
	const auto &tris = triangulation.triangles();
	for (size_t ti = 0; ti < tris.size(); ++ti) {
		const auto &t = tris[ti];
		const double ax = r[2 * t[0]], ay = r[2 * t[0] + 1];
		const double bx = r[2 * t[1]], by = r[2 * t[1] + 1];
		const double cx = r[2 * t[2]], cy = r[2 * t[2] + 1];
		const double det = (by - cy) * (ax - cx) + (cx - bx) * (ay - cy);
		w.toBarycentric_.push_back({ (by - cy) / det, (cx - bx) / det,
		                             (-(by - cy) * cx - (cx - bx) * cy) / det,
		                             (cy - ay) / det, (ax - cx) / det,
		                             (-(cy - ay) * cx - (ax - cx) * cy) / det });
		const int x0 = std::max(0, static_cast<int>(std::floor(std::min({ ax, bx, cx }))));
		const int x1 = std::min(w.size_.width - 1,
		                        static_cast<int>(std::ceil(std::max({ ax, bx, cx }))));
		const int y0 = std::max(0, static_cast<int>(std::floor(std::min({ ay, by, cy }))));
		const int y1 = std::min(w.size_.height - 1,
		                        static_cast<int>(std::ceil(std::max({ ay, by, cy }))));
		for (int y = y0; y <= y1; ++y) {
			int32_t *row = owner.ptr<int32_t>(y);
			for (int x = x0; x <= x1; ++x) {
				double l0, l1, l2;
				const bool ok =
				        barycentric(x, y, ax, ay, bx, by, cx, cy, l0, l1, l2);
				constexpr double eps = -1e-9;
				if (ok && l0 >= eps && l1 >= eps && l2 >= eps && row[x] < 0)
					row[x] = static_cast<int32_t>(ti);
			}
		}
	}
	// Pixels in row-major order: the order of every appearance vector.
	for (int y = 0; y < w.size_.height; ++y) {
		const int32_t *row = owner.ptr<int32_t>(y);
		for (int x = 0; x < w.size_.width; ++x) {
			if (row[x] < 0)
				continue;
			w.px_.push_back(x);
			w.py_.push_back(y);
			w.tri_.push_back(row[x]);
			w.mask_.at<uint8_t>(y, x) = 255;
		}
	}
	if (w.px_.empty())
		return Error{ ErrorCode::InvalidArgument, "the reference shape covers no pixels" };
	return w;
}

namespace {

// Bilinear sample of a point known to lie at least one pixel inside the image.
template <typename T, int C>
inline void sampleInside(const cv::Mat &img, float x, float y, float *out)
{
	const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
	const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
	const T *r0 = img.ptr<T>(y0) + x0 * C;
	const T *r1 = r0 + img.step1();
	for (int c = 0; c < C; ++c) {
		const float a = static_cast<float>(r0[c]), b = static_cast<float>(r0[C + c]);
		const float d = static_cast<float>(r1[c]), e = static_cast<float>(r1[C + c]);
		const float top = a + fx * (b - a), bottom = d + fx * (e - d);
		out[c] = top + fy * (bottom - top);
	}
}

template <typename T, int C, bool Inside>
void warpPixels(const cv::Mat &image, const std::vector<int32_t> &px,
                const std::vector<int32_t> &py, const std::vector<int32_t> &tri,
                const float *affine, float *out)
{
	const size_t n = px.size();
	for (size_t i = 0; i < n; ++i) {
		const float *a = affine + 6 * tri[i];
		const float u = static_cast<float>(px[i]), v = static_cast<float>(py[i]);
		const float x = a[0] * u + a[1] * v + a[2];
		const float y = a[3] * u + a[4] * v + a[5];
		if constexpr (Inside)
			sampleInside<T, C>(image, x, y, out + C * i);
		else
			sample<T, C>(image, x, y, out + C * i);
	}
}

} // namespace

void PiecewiseAffineWarp::warpToReference(const cv::Mat &image, const ShapeVector &shape,
                                          float *out) const
{
	const int type = image.type();
	CV_Assert(type == CV_32FC1 || type == CV_32FC2 || type == CV_8UC1 || type == CV_8UC3);
	CV_Assert(shape.size() == reference_.size());

	// Each triangle's affine map from reference pixels into the image:
	// X = l0 (s_a - s_c) + l1 (s_b - s_c) + s_c with l0, l1 affine in (x, y).
	thread_local std::vector<float> affine;
	affine.resize(6 * toBarycentric_.size());
	const auto &tris = triangulation_.triangles();
	const double *s = shape.data();
	for (size_t ti = 0; ti < tris.size(); ++ti) {
		const auto &t = tris[ti];
		const auto &m = toBarycentric_[ti];
		const double *sa = s + 2 * t[0], *sb = s + 2 * t[1], *sc = s + 2 * t[2];
		float *a = affine.data() + 6 * ti;
		for (int d = 0; d < 2; ++d) {
			const double da = sa[d] - sc[d], db = sb[d] - sc[d];
			a[3 * d + 0] = static_cast<float>(m[0] * da + m[3] * db);
			a[3 * d + 1] = static_cast<float>(m[1] * da + m[4] * db);
			a[3 * d + 2] = static_cast<float>(m[2] * da + m[5] * db + sc[d]);
		}
	}

	// Every sample is a convex combination of the shape's points: when they all
	// lie a pixel inside the image, no sample needs clamping. (A non-finite shape
	// takes the clamped path, which is safe with NaN.)
	const Eigen::Map<const Eigen::Matrix2Xd> pts(s, 2,
	                                             static_cast<Eigen::Index>(shape.size() / 2));
	const bool inside = shape.allFinite() && pts.row(0).minCoeff() >= 1 &&
	                    pts.row(1).minCoeff() >= 1 && pts.row(0).maxCoeff() <= image.cols - 3 &&
	                    pts.row(1).maxCoeff() <= image.rows - 3;
	const float *a = affine.data();
	if (type == CV_32FC1)
		inside ? warpPixels<float, 1, true>(image, px_, py_, tri_, a, out)
		       : warpPixels<float, 1, false>(image, px_, py_, tri_, a, out);
	else if (type == CV_32FC2)
		inside ? warpPixels<float, 2, true>(image, px_, py_, tri_, a, out)
		       : warpPixels<float, 2, false>(image, px_, py_, tri_, a, out);
	else if (type == CV_8UC1)
		inside ? warpPixels<uint8_t, 1, true>(image, px_, py_, tri_, a, out)
		       : warpPixels<uint8_t, 1, false>(image, px_, py_, tri_, a, out);
	else
		inside ? warpPixels<uint8_t, 3, true>(image, px_, py_, tri_, a, out)
		       : warpPixels<uint8_t, 3, false>(image, px_, py_, tri_, a, out);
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
		// Filled by hand: Mat::setTo allocates a scratch buffer on every call.
		const uint8_t fill = cv::saturate_cast<uint8_t>(background);
		for (int y = 0; y < out.rows; ++y)
			std::fill_n(out.ptr<uint8_t>(y), 3 * out.cols, fill);
		for (size_t i = 0; i < px_.size(); ++i) {
			uint8_t *o = out.ptr<uint8_t>(py_[i]) + 3 * px_[i];
			for (int c = 0; c < 3; ++c)
				o[c] = cv::saturate_cast<uint8_t>(
				        values[3 * i + static_cast<size_t>(c)]);
		}
	} else {
		out.create(size_, CV_32FC1);
		for (int y = 0; y < out.rows; ++y)
			std::fill_n(out.ptr<float>(y), out.cols, background);
		for (size_t i = 0; i < px_.size(); ++i)
			out.at<float>(py_[i], px_[i]) = values[i];
	}
}

} // namespace th
