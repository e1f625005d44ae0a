#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/LU>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "synthetic_face.h"
#include "tracking/piecewise_affine_warp.h"

namespace th {
namespace {

// A smooth analytic texture, so that tests can sample it exactly anywhere.
float texture(double x, double y)
{
	return static_cast<float>(100 + 50 * std::sin(x / 7) * std::cos(y / 9) + 0.3 * x);
}

// An affine map p -> m p + t.
struct Affine {
	Eigen::Matrix2d m = Eigen::Matrix2d::Identity();
	Eigen::Vector2d t = Eigen::Vector2d::Zero();

	ShapeVector apply(const ShapeVector &s) const
	{
		ShapeVector out(s.size());
		for (Eigen::Index i = 0; i < s.size() / 2; ++i)
			out.segment<2>(2 * i) = m * s.segment<2>(2 * i) + t;
		return out;
	}
};

cv::Mat textureImage(const Affine &map = {})
{
	// Pixel p shows the texture at map^-1(p), evaluated exactly.
	const Eigen::Matrix2d inv = map.m.inverse();
	cv::Mat img(test::kImageSize, test::kImageSize, CV_32FC1);
	for (int y = 0; y < img.rows; ++y)
		for (int x = 0; x < img.cols; ++x) {
			const Eigen::Vector2d q = inv * (Eigen::Vector2d(x, y) - map.t);
			img.at<float>(y, x) = texture(q.x(), q.y());
		}
	return img;
}

struct Fixture {
	PiecewiseAffineWarp warp;
	ShapeVector shape; // where the face lies in the test images: not an affine image of the
	                   // reference

	Fixture()
	{
		test::FaceParams ref;
		ref.cx = ref.cy = 0;
		const ShapeVector reference = test::faceLandmarks(ref);
		Result<Triangulation> tri = Triangulation::delaunay(reference);
		EXPECT_TRUE(tri);
		Result<PiecewiseAffineWarp> w = PiecewiseAffineWarp::create(reference, *tri);
		EXPECT_TRUE(w) << w.error().message();
		warp = std::move(*w);
		test::FaceParams p;
		p.mouthOpen = 1;
		p.mouthWidth = -1;
		p.brow = 1;
		p.scale = 28;
		p.angle = 0.2;
		p.cx = 78;
		p.cy = 83;
		shape = test::faceLandmarks(p);
	}
};

TEST(PiecewiseAffineWarp, FrameAndMask)
{
	const Fixture f;
	const PiecewiseAffineWarp &w = f.warp;
	EXPECT_EQ(w.numPoints(), test::kFacePoints);
	EXPECT_EQ(w.mask().size(), w.size());
	EXPECT_EQ(w.numPixels(), cv::countNonZero(w.mask()));
	ASSERT_EQ(w.pixelX().size(), static_cast<size_t>(w.numPixels()));
	for (size_t i = 0; i < w.pixelX().size(); ++i)
		ASSERT_EQ(w.mask().at<uint8_t>(w.pixelY()[i], w.pixelX()[i]), 255);
	// The reference is shifted into the frame with a one-pixel margin.
	double minX = 1e9, minY = 1e9;
	std::vector<cv::Point2f> pts;
	for (int i = 0; i < w.numPoints(); ++i) {
		minX = std::min(minX, w.reference()[2 * i]);
		minY = std::min(minY, w.reference()[2 * i + 1]);
		pts.emplace_back(static_cast<float>(w.reference()[2 * i]),
		                 static_cast<float>(w.reference()[2 * i + 1]));
	}
	EXPECT_DOUBLE_EQ(minX, 1);
	EXPECT_DOUBLE_EQ(minY, 1);
	// The face region is the convex hull of the points (Delaunay covers it), to
	// within the pixels along its edge.
	std::vector<cv::Point2f> hull;
	cv::convexHull(pts, hull);
	EXPECT_NEAR(w.numPixels(), cv::contourArea(hull), cv::arcLength(hull, true) / 2);
}

TEST(PiecewiseAffineWarp, RefusesATriangulationThatDoesNotFit)
{
	ShapeVector s(8);
	s << 0, 0, 10, 0, 10, 10, 0, 10;
	Result<Triangulation> tri = Triangulation::fromTriangles({ { 0, 1, 2 }, { 0, 2, 4 } }, 5);
	ASSERT_TRUE(tri);
	EXPECT_FALSE(PiecewiseAffineWarp::create(s, *tri));
	EXPECT_FALSE(PiecewiseAffineWarp::create(s, Triangulation{}));
}

TEST(PiecewiseAffineWarp, AtTheReferenceShapeItSamplesThePixelsThemselves)
{
	const Fixture f;
	const cv::Mat img = textureImage();
	std::vector<float> out(static_cast<size_t>(f.warp.numPixels()));
	f.warp.warpToReference(img, f.warp.reference(), out.data());
	double worst = 0;
	for (size_t i = 0; i < out.size(); ++i)
		worst = std::max(worst, static_cast<double>(std::abs(
		                                out[i] - img.at<float>(f.warp.pixelY()[i],
		                                                       f.warp.pixelX()[i]))));
	EXPECT_LT(worst, 1e-3);
}

TEST(PiecewiseAffineWarp, ToTheReferenceAndBackReproducesTheFace)
{
	const Fixture f;
	const cv::Mat img = textureImage();
	std::vector<float> ref(static_cast<size_t>(f.warp.numPixels()));
	f.warp.warpToReference(img, f.shape, ref.data());
	cv::Mat refImage;
	f.warp.toImage(ref.data(), 1, refImage);
	ASSERT_EQ(refImage.size(), f.warp.size());
	ASSERT_EQ(refImage.type(), CV_32FC1);

	constexpr float kUntouched = -1000;
	cv::Mat back(img.size(), CV_32FC1, cv::Scalar(kUntouched));
	f.warp.warpFromReference(refImage, f.shape, back);
	cv::Mat drawn = back != kUntouched;
	// The face region is the hull of the shape: about that many pixels were drawn.
	std::vector<cv::Point2f> pts;
	for (int i = 0; i < test::kFacePoints; ++i)
		pts.emplace_back(static_cast<float>(f.shape[2 * i]),
		                 static_cast<float>(f.shape[2 * i + 1]));
	std::vector<cv::Point2f> hull;
	cv::convexHull(pts, hull);
	EXPECT_NEAR(cv::countNonZero(drawn), cv::contourArea(hull), cv::arcLength(hull, true));
	// Inside (away from the edge, where the reference image meets its background)
	// the round trip costs two bilinear interpolations of a smooth texture.
	cv::Mat inner;
	cv::erode(drawn, inner, cv::Mat::ones(5, 5, CV_8U));
	double worst = 0, sum = 0;
	int count = 0;
	for (int y = 0; y < img.rows; ++y)
		for (int x = 0; x < img.cols; ++x)
			if (inner.at<uint8_t>(y, x)) {
				const double e =
				        std::abs(back.at<float>(y, x) - img.at<float>(y, x));
				worst = std::max(worst, e);
				sum += e;
				++count;
			}
	ASSERT_GT(count, 1000);
	EXPECT_LT(worst, 1.5);
	EXPECT_LT(sum / count, 0.3);
}

TEST(PiecewiseAffineWarp, AnAffineImageOfTheFaceGivesTheSameReferencePixels)
{
	const Fixture f;
	// Rotation, anisotropic scale and shear about the centre of the face (so that
	// it stays in the image), then a shift.
	const double r = 10 * std::numbers::pi / 180;
	Affine about;
	about.m << 1.1 * std::cos(r), -std::sin(r) + 0.15, std::sin(r), 0.9 * std::cos(r);
	const Eigen::Vector2d c = shapeCentroid(f.shape);
	about.t = c - about.m * c + Eigen::Vector2d(-6, 9);
	const cv::Mat img = textureImage(), moved = textureImage(about);
	std::vector<float> a(static_cast<size_t>(f.warp.numPixels())), b(a.size());
	f.warp.warpToReference(img, f.shape, a.data());
	f.warp.warpToReference(moved, about.apply(f.shape), b.data());
	double worst = 0, sum = 0;
	for (size_t i = 0; i < a.size(); ++i) {
		const double e = std::abs(a[i] - b[i]);
		worst = std::max(worst, e);
		sum += e;
	}
	EXPECT_LT(worst, 1.5);
	EXPECT_LT(sum / static_cast<double>(a.size()), 0.3);
}

TEST(PiecewiseAffineWarp, ColourChannelsAreInterleaved)
{
	const Fixture f;
	test::FaceParams p;
	const cv::Mat bgr = test::renderFace(p);
	const ShapeVector at = test::faceLandmarks(p);
	const int n = f.warp.numPixels();
	std::vector<float> colour(static_cast<size_t>(3 * n)), single(static_cast<size_t>(n));
	f.warp.warpToReference(bgr, at, colour.data());
	std::vector<cv::Mat> planes;
	cv::split(bgr, planes);
	for (int c = 0; c < 3; ++c) {
		f.warp.warpToReference(planes[static_cast<size_t>(c)], at, single.data());
		for (int i = 0; i < n; ++i)
			ASSERT_FLOAT_EQ(colour[static_cast<size_t>(3 * i + c)],
			                single[static_cast<size_t>(i)])
			        << "channel " << c << " pixel " << i;
	}
	// And the colour image drawn back has the face where the shape says.
	cv::Mat refImage;
	f.warp.toImage(colour.data(), 3, refImage);
	ASSERT_EQ(refImage.type(), CV_8UC3);
	cv::Mat canvas(bgr.size(), CV_8UC3, cv::Scalar::all(0));
	f.warp.warpFromReference(refImage, at, canvas);
	cv::Mat diff;
	cv::absdiff(canvas, bgr, diff);
	cv::Mat drawn;
	cv::cvtColor(canvas, drawn, cv::COLOR_BGR2GRAY);
	cv::erode(drawn > 0, drawn, cv::Mat::ones(5, 5, CV_8U));
	EXPECT_LT(cv::mean(diff, drawn)[1], 3.0);
}

TEST(PiecewiseAffineWarp, TwoFeatureChannelsAreInterleaved)
{
	const Fixture f;
	test::FaceParams p;
	const cv::Mat bgr = test::renderFace(p);
	const ShapeVector at = test::faceLandmarks(p);
	const int n = f.warp.numPixels();
	std::vector<cv::Mat> planes;
	cv::split(bgr, planes);
	cv::Mat a, b, two;
	planes[0].convertTo(a, CV_32F);
	planes[2].convertTo(b, CV_32F, 0.5, 3);
	cv::merge(std::vector<cv::Mat>{ a, b }, two);
	ASSERT_EQ(two.type(), CV_32FC2);
	std::vector<float> both(static_cast<size_t>(2 * n)), single(static_cast<size_t>(n));
	// Inside the image and, moved off its edge, clamped: both paths.
	for (const ShapeVector &shape : { at, test::perturb(at, 1.0, 0, -70, 0) }) {
		f.warp.warpToReference(two, shape, both.data());
		for (int c = 0; c < 2; ++c) {
			f.warp.warpToReference(c == 0 ? a : b, shape, single.data());
			for (int i = 0; i < n; ++i)
				ASSERT_FLOAT_EQ(both[static_cast<size_t>(2 * i + c)],
				                single[static_cast<size_t>(i)])
				        << "channel " << c << " pixel " << i;
		}
	}
}

TEST(PiecewiseAffineWarp, ShapesOutsideTheImageAreClampedNotOverrun)
{
	const Fixture f;
	const cv::Mat img = textureImage();
	std::vector<float> out(static_cast<size_t>(f.warp.numPixels()));
	f.warp.warpToReference(img, f.shape.array() - 500.0, out.data());
	// Every sample clamps to the top-left pixel.
	for (float v : out)
		ASSERT_FLOAT_EQ(v, img.at<float>(0, 0));
	cv::Mat back(img.size(), CV_32FC1, cv::Scalar(7));
	cv::Mat refImage;
	f.warp.toImage(out.data(), 1, refImage);
	f.warp.warpFromReference(refImage, f.shape.array() + 500.0, back);
	EXPECT_EQ(cv::countNonZero(back != 7), 0);
}

TEST(PiecewiseAffineWarp, ANonFiniteShapeReadsAndWritesNothingOutside)
{
	// What a diverged fit might hand over: it must not read or write out of bounds.
	const Fixture f;
	const cv::Mat img = textureImage();
	ShapeVector bad = f.shape;
	bad[4] = std::nan("");
	bad[9] = std::numeric_limits<double>::infinity();
	bad[12] = -std::numeric_limits<double>::infinity();
	std::vector<float> out(static_cast<size_t>(f.warp.numPixels()));
	f.warp.warpToReference(img, bad, out.data());
	f.warp.warpToReference(img, ShapeVector::Constant(bad.size(), std::nan("")), out.data());
	for (float v : out)
		ASSERT_TRUE(std::isfinite(v));
	cv::Mat refImage;
	f.warp.toImage(out.data(), 1, refImage);
	cv::Mat back(img.size(), CV_32FC1, cv::Scalar(7));
	f.warp.warpFromReference(refImage, bad, back);
	EXPECT_EQ(cv::countNonZero(back != 7), 0);
}

} // namespace
} // namespace th
