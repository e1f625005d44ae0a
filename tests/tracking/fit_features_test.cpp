// The fitter's features: grey levels passed through, and image gradient
// orientations.

#include <cmath>

#include <gtest/gtest.h>

#include "tracking/fit_features.h"

namespace th {
namespace {

TEST(FitFeatures, GreyLevelsAreTheImageItself)
{
	cv::Mat grey(20, 30, CV_32FC1, cv::Scalar(50));
	FitFeatureExtractor e;
	const cv::Mat &out = e.compute(FitFeatures{}, grey);
	EXPECT_EQ(out.data, grey.data);
	EXPECT_EQ(FitFeatures{}.channels(), 1);
	EXPECT_STREQ(FitFeatures{}.name(), "grey");
}

TEST(FitFeatures, GradientOrientationsAreUnitVectorsAlongTheGradient)
{
	// A ramp rising 4 grey levels a pixel at 30 degrees.
	const double angle = 30 * M_PI / 180;
	cv::Mat grey(40, 40, CV_32FC1);
	for (int y = 0; y < grey.rows; ++y)
		for (int x = 0; x < grey.cols; ++x)
			grey.at<float>(y, x) =
			        static_cast<float>(4 * (x * std::cos(angle) + y * std::sin(angle)));
	FitFeatures f{ FitFeatureKind::GradientOrientations, 0.01f };
	EXPECT_EQ(f.channels(), 2);
	EXPECT_STREQ(f.name(), "igo");
	FitFeatureExtractor e;
	const cv::Mat &out = e.compute(f, grey);
	ASSERT_EQ(out.type(), CV_32FC2);
	ASSERT_EQ(out.size(), grey.size());
	const cv::Vec2f v = out.at<cv::Vec2f>(20, 20);
	EXPECT_NEAR(v[0], std::cos(angle), 1e-4);
	EXPECT_NEAR(v[1], std::sin(angle), 1e-4);
	// Gain does not change an orientation.
	cv::Mat brighter = 3 * grey + 40;
	FitFeatureExtractor e2;
	const cv::Vec2f w = e2.compute(f, brighter).at<cv::Vec2f>(20, 20);
	EXPECT_NEAR(w[0], v[0], 1e-5);
	EXPECT_NEAR(w[1], v[1], 1e-5);
	// epsilon shortens weak gradients: |g| = 4, epsilon = 4 gives 1/sqrt(2).
	f.epsilon = 4;
	const cv::Vec2f s = e.compute(f, grey).at<cv::Vec2f>(20, 20);
	EXPECT_NEAR(std::hypot(s[0], s[1]), 1 / std::sqrt(2.0), 1e-4);
}

TEST(FitFeatures, AFlatImageHasNoOrientation)
{
	cv::Mat flat(16, 16, CV_32FC1, cv::Scalar(120));
	FitFeatureExtractor e;
	const cv::Mat &out = e.compute({ FitFeatureKind::GradientOrientations, 10 }, flat);
	EXPECT_EQ(cv::countNonZero(out.reshape(1)), 0);
}

TEST(FitFeatures, KindsByName)
{
	EXPECT_EQ(*fitFeatureKind("grey"), FitFeatureKind::Grey);
	EXPECT_EQ(*fitFeatureKind("igo"), FitFeatureKind::GradientOrientations);
	Result<FitFeatureKind> bad = fitFeatureKind("hog");
	ASSERT_FALSE(bad);
	EXPECT_NE(bad.error().message().find("grey or igo"), std::string::npos);
}

} // namespace
} // namespace th
