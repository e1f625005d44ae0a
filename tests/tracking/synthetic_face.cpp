#include "synthetic_face.h"

#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

namespace th::test {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kShift = 4; // fillPoly's fractional bits: sub-pixel vertices
constexpr double kSkinRx = 1.0, kSkinRy = 1.25;

struct Frame {
	double c, s, scale, cx, cy;
	explicit Frame(const FaceParams &p)
	        : c(std::cos(p.angle)), s(std::sin(p.angle)), scale(p.scale), cx(p.cx), cy(p.cy)
	{}
	cv::Point2d map(double x, double y) const
	{
		return { cx + scale * (c * x - s * y), cy + scale * (s * x + c * y) };
	}
	cv::Point fixed(double x, double y) const
	{
		const cv::Point2d q = map(x, y);
		return { static_cast<int>(std::lround(q.x * (1 << kShift))),
			 static_cast<int>(std::lround(q.y * (1 << kShift))) };
	}
};

// Face-frame positions of the landmarks: the outline (slightly outside the skin, so
// that the reference frame sees the skin's edge), eye corners, brows, nose, mouth.
std::vector<cv::Point2d> facePoints(const FaceParams &p)
{
	std::vector<cv::Point2d> pts;
	for (int k = 0; k < 10; ++k) {
		const double t = -kPi / 2 + 2 * kPi * k / 10;
		pts.emplace_back(1.1 * kSkinRx * std::cos(t), 1.1 * kSkinRy * std::sin(t));
	}
	pts.emplace_back(-0.55, -0.25);
	pts.emplace_back(-0.2, -0.25);
	pts.emplace_back(0.2, -0.25);
	pts.emplace_back(0.55, -0.25);
	pts.emplace_back(-0.38, -0.52 - 0.1 * p.brow);
	pts.emplace_back(0.38, -0.52 - 0.1 * p.brow);
	pts.emplace_back(0, -0.1);
	pts.emplace_back(0, 0.28);
	pts.emplace_back(-0.36 - 0.08 * p.mouthWidth, 0.62);
	pts.emplace_back(0, 0.55 - 0.06 * p.mouthOpen);
	pts.emplace_back(0.36 + 0.08 * p.mouthWidth, 0.62);
	pts.emplace_back(0, 0.68 + 0.22 * p.mouthOpen);
	return pts;
}

void fillEllipse(cv::Mat &img, const Frame &f, double x0, double y0, double rx, double ry,
                 const cv::Scalar &colour)
{
	std::vector<cv::Point> poly;
	for (int k = 0; k < 48; ++k) {
		const double t = 2 * kPi * k / 48;
		poly.push_back(f.fixed(x0 + rx * std::cos(t), y0 + ry * std::sin(t)));
	}
	cv::fillPoly(img, std::vector<std::vector<cv::Point>>{ poly }, colour, cv::LINE_AA, kShift);
}

// The lips: an upper and a lower half-ellipse between the corners, through the top
// and bottom landmarks; `k` shrinks it for the inside of the mouth.
void fillMouth(cv::Mat &img, const Frame &f, const std::vector<cv::Point2d> &pts, double k,
               const cv::Scalar &colour)
{
	const cv::Point2d l = pts[18], t = pts[19], r = pts[20], b = pts[21];
	const double xc = (l.x + r.x) / 2, yc = l.y, hw = k * (r.x - l.x) / 2;
	const double up = k * (yc - t.y), down = k * (b.y - yc);
	std::vector<cv::Point> poly;
	for (int i = 0; i <= 24; ++i) {
		const double a = kPi * i / 24;
		poly.push_back(f.fixed(xc - hw * std::cos(a), yc - up * std::sin(a)));
	}
	for (int i = 23; i >= 1; --i) {
		const double a = kPi * i / 24;
		poly.push_back(f.fixed(xc - hw * std::cos(a), yc + down * std::sin(a)));
	}
	cv::fillPoly(img, std::vector<std::vector<cv::Point>>{ poly }, colour, cv::LINE_AA, kShift);
}

} // namespace

ShapeVector faceLandmarks(const FaceParams &p)
{
	const Frame f(p);
	const std::vector<cv::Point2d> pts = facePoints(p);
	ShapeVector s(2 * kFacePoints);
	for (int i = 0; i < kFacePoints; ++i) {
		const cv::Point2d q =
		        f.map(pts[static_cast<size_t>(i)].x, pts[static_cast<size_t>(i)].y);
		s[2 * i] = q.x;
		s[2 * i + 1] = q.y;
	}
	return s;
}

cv::Mat renderFace(const FaceParams &p)
{
	const Frame f(p);
	const std::vector<cv::Point2d> pts = facePoints(p);
	// Background: a gentle ramp unrelated to the face.
	cv::Mat img(kImageSize, kImageSize, CV_8UC3);
	for (int y = 0; y < kImageSize; ++y)
		for (int x = 0; x < kImageSize; ++x)
			img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uint8_t>(60 + x / 8),
			                                    static_cast<uint8_t>(75 + y / 8), 55);
	fillEllipse(img, f, 0, 0, kSkinRx, kSkinRy, { 120, 150, 190 });
	fillEllipse(img, f, -0.6, 0.3, 0.18, 0.15, { 105, 125, 205 });
	fillEllipse(img, f, 0.6, 0.3, 0.18, 0.15, { 105, 125, 205 });
	for (int eye = 0; eye < 2; ++eye) {
		const cv::Point2d a = pts[static_cast<size_t>(10 + 2 * eye)];
		const cv::Point2d b = pts[static_cast<size_t>(11 + 2 * eye)];
		const double ex = (a.x + b.x) / 2, ey = (a.y + b.y) / 2;
		fillEllipse(img, f, ex, ey, std::abs(b.x - a.x) / 2, 0.11, { 235, 235, 235 });
		fillEllipse(img, f, ex, ey, 0.075, 0.075, { 40, 30, 20 });
	}
	for (int brow = 0; brow < 2; ++brow) {
		const cv::Point2d c = pts[static_cast<size_t>(14 + brow)];
		const std::vector<cv::Point> line{ f.fixed(c.x - 0.2, c.y + 0.05),
			                           f.fixed(c.x, c.y),
			                           f.fixed(c.x + 0.2, c.y + 0.05) };
		cv::polylines(img, std::vector<std::vector<cv::Point>>{ line }, false,
		              { 40, 50, 70 },
		              std::max(1, static_cast<int>(std::lround(0.09 * p.scale))),
		              cv::LINE_AA, kShift);
	}
	const std::vector<cv::Point> nose{ f.fixed(0, -0.1), f.fixed(-0.13, 0.3),
		                           f.fixed(0.13, 0.3) };
	cv::fillPoly(img, std::vector<std::vector<cv::Point>>{ nose }, { 95, 120, 160 },
	             cv::LINE_AA, kShift);
	fillMouth(img, f, pts, 1.0, { 60, 60, 150 });
	fillMouth(img, f, pts, 0.6, { 30, 20, 45 });
	cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
	if (p.gain != 1)
		img.convertTo(img, -1, p.gain);
	return img;
}

FaceSet trainingFaces(int count)
{
	FaceSet set;
	for (int i = 0; i < count; ++i) {
		// A deterministic spread over the ranges (co-prime strides, no RNG).
		FaceParams p;
		p.mouthOpen = (i % 4) / 3.0;
		p.mouthWidth = ((i / 4) % 3) - 1.0;
		p.brow = ((i * 7) % 5) / 2.0 - 1.0;
		p.scale = 22 + (i * 3) % 5;
		p.angle = ((i * 5) % 7 - 3) * 1.5 * kPi / 180;
		p.cx = 80 + ((i * 3) % 7 - 3) * 2.0;
		p.cy = 80 + ((i * 5) % 7 - 3) * 2.0;
		p.gain = 0.9 + 0.05 * ((i * 2) % 5);
		set.params.push_back(p);
		set.images.push_back(renderFace(p));
		set.shapes.push_back(faceLandmarks(p));
	}
	return set;
}

FaceModelOptions syntheticModelOptions()
{
	FaceModelOptions o;
	o.shape.varianceShare = 0.999;
	o.shape.maxComponents = 3;
	o.fitLevels = 2;
	o.pointScheme = "synthetic22";
	return o;
}

const FaceModel &syntheticModel()
{
	static const FaceModel model = [] {
		const FaceSet set = trainingFaces();
		Result<FaceModel> m =
		        FaceModel::train(set.images, set.shapes, syntheticModelOptions());
		if (!m)
			throw std::runtime_error("synthetic model: " + m.error().message());
		return std::move(*m);
	}();
	return model;
}

ShapeVector perturb(const ShapeVector &shape, double scale, double degrees, double dx, double dy)
{
	const Eigen::Vector2d c = shapeCentroid(shape);
	const SimilarityTransform about =
	        SimilarityTransform::fromScaleAngle(scale, degrees * kPi / 180, 0, 0);
	ShapeVector out(shape.size());
	for (Eigen::Index i = 0; i < shape.size() / 2; ++i) {
		const double x = shape[2 * i] - c.x(), y = shape[2 * i + 1] - c.y();
		const double c1 = 1 + about.a;
		out[2 * i] = c.x() + c1 * x - about.b * y + dx;
		out[2 * i + 1] = c.y() + about.b * x + c1 * y + dy;
	}
	return out;
}

double rmsPointError(const ShapeVector &a, const ShapeVector &b)
{
	return std::sqrt((a - b).squaredNorm() / static_cast<double>(a.size() / 2));
}

} // namespace th::test
