// Pearson's and Spearman's correlation: known values, ties, and the cases
// without an answer.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "platform/correlation.h"

namespace th {
namespace {

TEST(CorrelationTest, PearsonOfKnownSeries)
{
	const std::vector<double> x = { 1, 2, 3, 4, 5 };
	EXPECT_NEAR(pearsonCorrelation(x, std::vector<double>{ 2, 4, 6, 8, 10 }), 1.0, 1e-12);
	EXPECT_NEAR(pearsonCorrelation(x, std::vector<double>{ 5, 4, 3, 2, 1 }), -1.0, 1e-12);
	// x against x^2 about its middle: no linear relation.
	EXPECT_NEAR(pearsonCorrelation(x, std::vector<double>{ 4, 1, 0, 1, 4 }), 0.0, 1e-12);
	EXPECT_TRUE(std::isnan(pearsonCorrelation(x, std::vector<double>{ 1, 1, 1, 1, 1 })));
	EXPECT_TRUE(std::isnan(
	        pearsonCorrelation(std::vector<double>{ 1, 2 }, std::vector<double>{ 1, 2 })));
	EXPECT_TRUE(std::isnan(pearsonCorrelation(x, std::vector<double>{ 1, 2, 3 })));
}

TEST(CorrelationTest, SpearmanRanksWithTies)
{
	EXPECT_EQ(ranks(std::vector<double>{ 10, 30, 20, 20 }),
	          (std::vector<double>{ 1, 4, 2.5, 2.5 }));
	// Monotone but not linear: rank correlation 1.
	const std::vector<double> x = { 1, 2, 3, 4, 5 }, y = { 1, 8, 27, 64, 125 };
	EXPECT_LT(pearsonCorrelation(x, y), 1.0);
	EXPECT_DOUBLE_EQ(spearmanCorrelation(x, y), 1.0);
}

} // namespace
} // namespace th
