#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "synthetic_face.h"
#include "tracking/appearance_model.h"

namespace th {
namespace {

// Samples in a three-dimensional affine subspace of R^d.
Eigen::MatrixXd subspaceSamples(Eigen::Index d, int n)
{
	Eigen::MatrixXd basis(d, 3);
	Eigen::VectorXd mean(d);
	for (Eigen::Index i = 0; i < d; ++i) {
		basis(i, 0) = std::sin(0.1 * static_cast<double>(i));
		basis(i, 1) = std::cos(0.37 * static_cast<double>(i));
		basis(i, 2) = static_cast<double>(i % 7) - 3;
		mean[i] = 100 + static_cast<double>(i % 13);
	}
	Eigen::MatrixXd s(d, n);
	for (int j = 0; j < n; ++j)
		s.col(j) = mean +
		           basis * Eigen::Vector3d(10 * std::sin(j), 5 * std::cos(2.0 * j), j % 3);
	return s;
}

TEST(AppearanceModel, ProjectAndInstanceRoundTrip)
{
	const Eigen::MatrixXd samples = subspaceSamples(300, 12);
	AppearanceModelOptions o;
	o.varianceShare = 1.0;
	Result<AppearanceModel> m = AppearanceModel::trainFromSamples(samples, 1, o);
	ASSERT_TRUE(m) << m.error().message();
	ASSERT_EQ(m->numParams(), 3);
	EXPECT_EQ(m->dims(), 300);
	EXPECT_EQ(m->channels(), 1);
	// A sample in the span comes back from its parameters.
	std::vector<float> pixels(300), back(300);
	Eigen::VectorXd ba;
	for (int j = 0; j < samples.cols(); ++j) {
		for (int i = 0; i < 300; ++i)
			pixels[static_cast<size_t>(i)] = static_cast<float>(samples(i, j));
		m->project(pixels.data(), ba);
		ASSERT_EQ(ba.size(), 3);
		m->instance(ba, back.data());
		for (size_t i = 0; i < 300; ++i)
			ASSERT_NEAR(back[i], pixels[i], 1e-3) << "sample " << j << " value " << i;
	}
	// And parameters come back from their instance.
	const Eigen::Vector3d b(4, -2, 0.5);
	m->instance(b, back.data());
	m->project(back.data(), ba);
	EXPECT_LT((ba - b).norm(), 1e-3);
	// The mean is the zero vector of b_a.
	for (int i = 0; i < 300; ++i)
		pixels[static_cast<size_t>(i)] = m->mean()[i];
	m->project(pixels.data(), ba);
	EXPECT_LT(ba.norm(), 1e-3);
}

TEST(AppearanceModel, TrainsOnImagesThroughTheWarp)
{
	const test::FaceSet set = test::trainingFaces(6);
	Result<ShapeModel> shape = ShapeModel::train(set.shapes);
	ASSERT_TRUE(shape);
	const ShapeVector ref = shape->mean() * 20.0;
	Result<Triangulation> tri = Triangulation::delaunay(ref);
	ASSERT_TRUE(tri);
	Result<PiecewiseAffineWarp> warp = PiecewiseAffineWarp::create(ref, *tri);
	ASSERT_TRUE(warp);
	for (int channels : { 1, 3 }) {
		Result<AppearanceModel> m =
		        AppearanceModel::train(*warp, set.images, set.shapes, channels);
		ASSERT_TRUE(m) << m.error().message();
		EXPECT_EQ(m->channels(), channels);
		EXPECT_EQ(m->dims(), static_cast<Eigen::Index>(warp->numPixels()) * channels);
		EXPECT_GE(m->numParams(), 1);
		// A training face is explained by the model to a few grey levels.
		std::vector<float> pixels(static_cast<size_t>(m->dims())), back(pixels.size());
		cv::Mat grey;
		toGreyFloat(set.images[2], grey);
		warp->warpToReference(channels == 3 ? set.images[2] : grey, set.shapes[2],
		                      pixels.data());
		Eigen::VectorXd ba;
		m->project(pixels.data(), ba);
		m->instance(ba, back.data());
		double sum = 0;
		for (size_t i = 0; i < pixels.size(); ++i)
			sum += std::pow(back[i] - pixels[i], 2);
		EXPECT_LT(std::sqrt(sum / static_cast<double>(pixels.size())), 3.0) << channels;
	}
}

TEST(AppearanceModel, RefusesBadInput)
{
	const test::FaceSet set = test::trainingFaces(3);
	Result<ShapeModel> shape = ShapeModel::train(set.shapes);
	ASSERT_TRUE(shape);
	const ShapeVector ref = shape->mean() * 20.0;
	Result<Triangulation> tri = Triangulation::delaunay(ref);
	ASSERT_TRUE(tri);
	Result<PiecewiseAffineWarp> warp = PiecewiseAffineWarp::create(ref, *tri);
	ASSERT_TRUE(warp);
	std::vector<cv::Mat> images = set.images;
	std::vector<ShapeVector> shapes = set.shapes;
	EXPECT_FALSE(AppearanceModel::train(*warp, images, shapes, 2));
	EXPECT_FALSE(AppearanceModel::train(*warp, { images[0] }, { shapes[0] }, 1));
	EXPECT_FALSE(AppearanceModel::train(*warp, images, { shapes[0], shapes[1] }, 1));
	std::vector<cv::Mat> grey = images;
	cv::cvtColor(images[1], grey[1], cv::COLOR_BGR2GRAY);
	Result<AppearanceModel> r = AppearanceModel::train(*warp, grey, shapes, 1);
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("training image 1"), std::string::npos);
	std::vector<ShapeVector> shortShapes = shapes;
	shortShapes[2] = shortShapes[2].head(10).eval();
	r = AppearanceModel::train(*warp, images, shortShapes, 1);
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("training shape 2"), std::string::npos);

	Eigen::VectorXf mean = Eigen::VectorXf::Ones(6);
	Eigen::MatrixXf comp = Eigen::MatrixXf::Identity(6, 2);
	Eigen::VectorXf var = Eigen::VectorXf::Ones(2);
	EXPECT_TRUE(AppearanceModel::fromParts(mean, comp, var, 3));
	// Two channels are the fitter's gradient orientations.
	EXPECT_TRUE(AppearanceModel::fromParts(mean, comp, var, 2));
	EXPECT_FALSE(AppearanceModel::fromParts(mean.head(5), comp.topRows(5), var, 2));
	EXPECT_FALSE(AppearanceModel::fromParts(mean, comp, var, 0));
	EXPECT_FALSE(AppearanceModel::fromParts(mean, comp, var, 4));
	EXPECT_FALSE(AppearanceModel::fromParts(mean, comp, Eigen::VectorXf::Ones(3), 1));
	EXPECT_FALSE(AppearanceModel::fromParts(mean.head(5), comp, var, 1));
	mean[3] = std::nanf("");
	EXPECT_EQ(AppearanceModel::fromParts(mean, comp, var, 1).error().code(),
	          ErrorCode::Corrupt);
}

TEST(AppearanceModel, GreyFloatConversion)
{
	const cv::Mat bgr = test::renderFace({});
	cv::Mat grey, expected;
	toGreyFloat(bgr, grey);
	ASSERT_EQ(grey.type(), CV_32FC1);
	cv::cvtColor(bgr, expected, cv::COLOR_BGR2GRAY);
	expected.convertTo(expected, CV_32F);
	EXPECT_EQ(cv::norm(grey, expected, cv::NORM_INF), 0);
	cv::Mat again;
	toGreyFloat(grey, again);
	EXPECT_EQ(cv::norm(again, grey, cv::NORM_INF), 0);
	EXPECT_NE(again.data, grey.data); // a copy, not a view
}

} // namespace
} // namespace th
