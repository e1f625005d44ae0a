#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "synth/trajectory_metrics.h"

namespace th {
namespace {

TEST(CompareParameters, RmseCorrelationAndGlobalVariance)
{
	Eigen::MatrixXd ref(4, 3), test(4, 3);
	ref << 1, 0, 5, 2, 1, 5, 3, 0, 5, 4, 1, 5;
	// Column 0: offset by 1 (r = 1, same variance); column 1: reversed sign and
	// doubled (r = -1, variance x4); column 2: constant reference.
	test << 2, 0, 4, 3, -2, 6, 4, 0, 4, 5, -2, 6;
	const Eigen::Vector3d scale(2, 1, 1);
	ParameterScores s = compareParameters(ref, test, scale);
	EXPECT_NEAR(s.rmse[0], 0.5, 1e-12); // RMSE 1 in units of 2
	EXPECT_NEAR(s.r[0], 1.0, 1e-12);
	EXPECT_NEAR(s.gvRatio[0], 1.0, 1e-12);
	EXPECT_NEAR(s.r[1], -1.0, 1e-12);
	EXPECT_NEAR(s.gvRatio[1], 4.0, 1e-12);
	EXPECT_NEAR(s.rmse[1], std::sqrt((0 + 9 + 0 + 9) / 4.0), 1e-12);
	EXPECT_EQ(s.r[2], 0.0);
	EXPECT_TRUE(std::isnan(s.gvRatio[2]));
	EXPECT_NEAR(s.rmse[2], 1.0, 1e-12);
}

TEST(DtwCost, IsZeroForIdenticalAndForgivesATimeShift)
{
	const int n = 50;
	Eigen::MatrixXd a(n, 1), shifted(n, 1), offset(n, 1);
	for (int i = 0; i < n; ++i) {
		a(i, 0) = std::sin(2 * std::numbers::pi * i / 25.0);
		shifted(i, 0) = std::sin(2 * std::numbers::pi * (i - 2) / 25.0);
		offset(i, 0) = a(i, 0) + 0.5;
	}
	EXPECT_NEAR(dtwCost(a, a), 0.0, 1e-12);
	// A constant against a constant cannot be warped closer: the cost is the
	// distance between them.
	EXPECT_NEAR(dtwCost(Eigen::MatrixXd::Zero(7, 1), Eigen::MatrixXd::Constant(4, 1, 0.5)), 0.5,
	            1e-12);
	// An offset signal is never cheaper than the offset's share that no warp removes.
	EXPECT_GT(dtwCost(a, offset), 0.1);
	// A shift by two frames mostly can: far below the frame-by-frame distance.
	const double direct = (a - shifted).cwiseAbs().mean();
	EXPECT_LT(dtwCost(a, shifted), 0.25 * direct);
	// Different lengths and dimensions.
	Eigen::MatrixXd b(3, 2), c(5, 2);
	b << 0, 0, 1, 1, 2, 2;
	c << 0, 0, 0, 0, 1, 1, 2, 2, 2, 2;
	EXPECT_NEAR(dtwCost(b, c), 0.0, 1e-12);
}

} // namespace
} // namespace th
