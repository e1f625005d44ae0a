#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "live/one_euro_filter.h"

namespace th {
namespace {

constexpr double kFps = 30.0;

// Frames until the filtered unit step (0 before t = 0, 1 from it) first reaches
// `level`: the filter's lag, in frames, at kFps.
int stepLag(const OneEuroParams &params, double level)
{
	OneEuroFilter f(1, params);
	double v = 0.0;
	f.filter({ &v, 1 }, -1.0 / kFps);
	for (int n = 0; n < 1000; ++n) {
		v = 1.0;
		f.filter({ &v, 1 }, n / kFps);
		if (v >= level)
			return n;
	}
	return -1;
}

TEST(OneEuroFilter, FirstSamplePassesAndConstantStays)
{
	OneEuroFilter f(3, { .minCutoff = 1.0, .beta = 0.5, .dCutoff = 1.0 });
	std::vector<double> v{ 1.0, -2.0, 3.5 };
	ASSERT_TRUE(f.filter(v, 0.0));
	EXPECT_EQ(v, (std::vector<double>{ 1.0, -2.0, 3.5 }));
	for (int n = 1; n < 50; ++n) {
		v = { 1.0, -2.0, 3.5 };
		ASSERT_TRUE(f.filter(v, n / kFps));
	}
	EXPECT_DOUBLE_EQ(v[0], 1.0);
	EXPECT_DOUBLE_EQ(v[1], -2.0);
	EXPECT_DOUBLE_EQ(v[2], 3.5);
}

TEST(OneEuroFilter, WithoutBetaItIsTheFirstOrderLowPass)
{
	// beta = 0: a fixed cutoff, so the step response is 1 - (1 - alpha)^(n+1).
	const OneEuroParams p{ .minCutoff = 1.0, .beta = 0.0, .dCutoff = 1.0 };
	OneEuroFilter f(1, p);
	const double dt = 1.0 / kFps;
	const double tau = 1.0 / (2.0 * std::numbers::pi * p.minCutoff);
	const double a = 1.0 / (1.0 + tau / dt);
	double v = 0.0;
	f.filter({ &v, 1 }, 0.0);
	for (int n = 1; n <= 20; ++n) {
		v = 1.0;
		f.filter({ &v, 1 }, n * dt);
		EXPECT_NEAR(v, 1.0 - std::pow(1.0 - a, n), 1e-12) << n;
	}
}

TEST(OneEuroFilter, BetaCutsTheLagOfAFastMove)
{
	const OneEuroParams slow{ .minCutoff = 1.0, .beta = 0.0, .dCutoff = 1.0 };
	const OneEuroParams fast{ .minCutoff = 1.0, .beta = 0.5, .dCutoff = 1.0 };
	EXPECT_LT(stepLag(fast, 0.5), stepLag(slow, 0.5));
	EXPECT_LT(stepLag(fast, 0.9), stepLag(slow, 0.9));
}

TEST(OneEuroFilter, ReducesJitterOfAStillSignal)
{
	// A still value with alternating +-1 noise: the output's swing is much smaller.
	OneEuroFilter f(1, { .minCutoff = 1.0, .beta = 0.0, .dCutoff = 1.0 });
	double lo = 1e9, hi = -1e9;
	for (int n = 0; n < 300; ++n) {
		double v = (n % 2 == 0) ? 1.0 : -1.0;
		f.filter({ &v, 1 }, n / kFps);
		if (n >= 200) {
			lo = std::min(lo, v);
			hi = std::max(hi, v);
		}
	}
	EXPECT_LT(hi - lo, 0.4);
}

TEST(OneEuroFilter, RepeatedTimestampAndWrongSize)
{
	OneEuroFilter f(2, {});
	std::vector<double> v{ 0.0, 0.0 };
	f.filter(v, 0.0);
	v = { 1.0, 1.0 };
	f.filter(v, 0.1);
	const std::vector<double> out = v;
	v = { 9.0, 9.0 };
	f.filter(v, 0.1);
	EXPECT_EQ(v, out);
	std::vector<double> wrong{ 1.0 };
	EXPECT_FALSE(f.filter(wrong, 0.2));
	EXPECT_EQ(wrong[0], 1.0);
	f.reset();
	v = { 5.0, 5.0 };
	f.filter(v, 0.3);
	EXPECT_EQ(v, (std::vector<double>{ 5.0, 5.0 }));
}

// The latency table of docs/live.md: frames at 30 fps until a unit step reaches
// half and 90% of its height.
TEST(OneEuroFilter, StepLagTable)
{
	const OneEuroParams settings[] = {
		{ 1.0, 0.0, 1.0 }, { 1.0, 0.5, 1.0 }, { 2.0, 0.0, 1.0 }, { 0.5, 1.0, 1.0 }
	};
	for (const OneEuroParams &p : settings) {
		const int half = stepLag(p, 0.5);
		const int ninety = stepLag(p, 0.9);
		ASSERT_GE(half, 0);
		ASSERT_GE(ninety, half);
		std::printf("min_cutoff %.1f Hz beta %.1f: 50%% after %d frames (%.0f ms), "
		            "90%% after %d frames (%.0f ms)\n",
		            p.minCutoff, p.beta, half, 1000.0 * half / kFps, ninety,
		            1000.0 * ninety / kFps);
	}
}

} // namespace
} // namespace th
