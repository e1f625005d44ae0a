#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "synth/hermite_trajectory.h"

namespace th {
namespace {

// Non-uniform times (as frame timestamps jitter) and values with every shape:
// peaks, plateaus, steps and monotone runs.
std::vector<double> jitteredTimes(int n, unsigned seed)
{
	std::mt19937 rng(seed);
	std::uniform_real_distribution<double> gap(0.02, 0.06);
	std::vector<double> t{ 0.25 };
	for (int i = 1; i < n; ++i)
		t.push_back(t.back() + gap(rng));
	return t;
}

Eigen::MatrixXd randomValues(int n, int dims, unsigned seed)
{
	std::mt19937 rng(seed);
	std::uniform_real_distribution<double> u(-2, 2);
	Eigen::MatrixXd v(n, dims);
	for (int i = 0; i < n; ++i)
		for (int k = 0; k < dims; ++k)
			v(i, k) = (i % 7 == 3 && i > 0) ? v(i - 1, k) : u(rng); // some plateaus
	return v;
}

HermiteTrajectory fitOrDie(std::vector<double> t, const Eigen::MatrixXd &v)
{
	Result<HermiteTrajectory> h = HermiteTrajectory::fit(std::move(t), v);
	EXPECT_TRUE(h) << (h ? "" : h.error().message());
	return h ? std::move(*h) : HermiteTrajectory{};
}

TEST(HermiteTrajectory, InterpolatesTheNodes)
{
	const std::vector<double> t = jitteredTimes(40, 1);
	const Eigen::MatrixXd v = randomValues(40, 3, 2);
	const HermiteTrajectory h = fitOrDie(t, v);
	ASSERT_EQ(h.nodes(), 40u);
	ASSERT_EQ(h.dims(), 3);
	std::vector<double> out(3);
	for (int i = 0; i < 40; ++i) {
		h.evaluate(t[static_cast<size_t>(i)], out);
		for (int k = 0; k < 3; ++k) {
			EXPECT_NEAR(out[static_cast<size_t>(k)], v(i, k), 1e-12) << i << "," << k;
			EXPECT_NEAR(h.evaluate(t[static_cast<size_t>(i)], k), v(i, k), 1e-12);
		}
	}
}

TEST(HermiteTrajectory, NeverLeavesTheRangeOfAnInterval)
{
	// The property Section 4 chose Hermite interpolation for: between two samples
	// the curve stays within their values, so no mouth opens wider than it did.
	const std::vector<double> t = jitteredTimes(60, 3);
	const Eigen::MatrixXd v = randomValues(60, 4, 4);
	const HermiteTrajectory h = fitOrDie(t, v);
	std::vector<double> out(4);
	for (size_t i = 0; i + 1 < t.size(); ++i)
		for (int s = 0; s <= 50; ++s) {
			const double at = t[i] + (t[i + 1] - t[i]) * s / 50.0;
			h.evaluate(at, out);
			for (int k = 0; k < 4; ++k) {
				const auto r = static_cast<Eigen::Index>(i);
				const double lo = std::min(v(r, k), v(r + 1, k));
				const double hi = std::max(v(r, k), v(r + 1, k));
				EXPECT_GE(out[static_cast<size_t>(k)], lo - 1e-12) << i << " " << s;
				EXPECT_LE(out[static_cast<size_t>(k)], hi + 1e-12) << i << " " << s;
			}
		}
}

TEST(HermiteTrajectory, NoOvershootOnAStep)
{
	// A mouth that opens at once: a natural cubic spline rings either side of the
	// step; this curve stays in [0, 1] and flat on the plateaus.
	const std::vector<double> t{ 0, 0.04, 0.08, 0.12, 0.16, 0.20, 0.24, 0.28 };
	Eigen::MatrixXd v(8, 1);
	v << 0, 0, 0, 0, 1, 1, 1, 1;
	const HermiteTrajectory h = fitOrDie(t, v);
	for (int s = 0; s <= 700; ++s) {
		const double at = 0.28 * s / 700.0;
		const double y = h.evaluate(at, 0);
		EXPECT_GE(y, 0.0) << at;
		EXPECT_LE(y, 1.0) << at;
		if (at <= 0.12) {
			EXPECT_EQ(y, 0.0) << at;
		}
		if (at >= 0.16) {
			EXPECT_EQ(y, 1.0) << at;
		}
	}
	// And it does go from 0 to 1 in between, monotonically.
	double last = 0;
	for (int s = 0; s <= 100; ++s) {
		const double y = h.evaluate(0.12 + 0.04 * s / 100.0, 0);
		EXPECT_GE(y, last);
		last = y;
	}
	EXPECT_EQ(last, 1.0);
}

TEST(HermiteTrajectory, MonotoneBetweenMonotoneNodes)
{
	// Increasing data with very uneven steps (where unconstrained cubics wiggle).
	const std::vector<double> t = jitteredTimes(30, 5);
	Eigen::MatrixXd v(30, 2);
	std::mt19937 rng(6);
	std::exponential_distribution<double> step(1.0);
	v(0, 0) = 0;
	v(0, 1) = 5;
	for (int i = 1; i < 30; ++i) {
		const double d = i % 5 == 0 ? 20 * step(rng) : 0.01 * step(rng);
		v(i, 0) = v(i - 1, 0) + d;
		v(i, 1) = v(i - 1, 1) - d; // decreasing in the other dimension
	}
	const HermiteTrajectory h = fitOrDie(t, v);
	std::vector<double> samples(2 * 2000);
	h.sample(t.front(), t.back(), 2000, samples);
	for (size_t i = 1; i < 2000; ++i) {
		EXPECT_GE(samples[2 * i], samples[2 * (i - 1)]) << i;
		EXPECT_LE(samples[2 * i + 1], samples[2 * (i - 1) + 1]) << i;
	}
}

TEST(HermiteTrajectory, ExactOnLinearData)
{
	for (bool uniform : { true, false }) {
		std::vector<double> t =
		        uniform ? std::vector<double>{ 0, 0.04, 0.08, 0.12, 0.16, 0.2 }
		                : jitteredTimes(12, 7);
		const auto n = static_cast<Eigen::Index>(t.size());
		Eigen::MatrixXd v(n, 3);
		for (Eigen::Index i = 0; i < n; ++i) {
			const double x = t[static_cast<size_t>(i)];
			v.row(i) << 3 * x - 1, -7 * x + 0.5, 2.0; // rising, falling, constant
		}
		const HermiteTrajectory h = fitOrDie(t, v);
		for (int s = 0; s <= 300; ++s) {
			const double x = t.front() + (t.back() - t.front()) * s / 300.0;
			const Eigen::VectorXd y = h(x);
			EXPECT_NEAR(y[0], 3 * x - 1, 1e-12) << x;
			EXPECT_NEAR(y[1], -7 * x + 0.5, 1e-12) << x;
			EXPECT_EQ(y[2], 2.0);
		}
	}
}

TEST(HermiteTrajectory, ClampsOutsideAndSamplesWithoutSurprises)
{
	const std::vector<double> t = jitteredTimes(10, 8);
	const Eigen::MatrixXd v = randomValues(10, 2, 9);
	const HermiteTrajectory h = fitOrDie(t, v);
	EXPECT_EQ(h.startTime(), t.front());
	EXPECT_EQ(h.endTime(), t.back());
	EXPECT_EQ(h.evaluate(t.front() - 5, 1), v(0, 1));
	EXPECT_EQ(h.evaluate(t.back() + 5, 0), v(9, 0));
	EXPECT_EQ(h.evaluate(std::nan(""), 0), v(0, 0));

	// sample(): both ends included, the span and Eigen forms agree with evaluate().
	std::vector<double> buf(5 * 2);
	const double a = t[2] + 0.001, b = t[7] - 0.003;
	h.sample(a, b, 5, buf);
	Eigen::MatrixXd m(5, 2);
	h.sample(a, b, m);
	for (int i = 0; i < 5; ++i) {
		const double at = a + (b - a) * i / 4.0;
		for (int k = 0; k < 2; ++k) {
			EXPECT_NEAR(buf[static_cast<size_t>(2 * i + k)], h.evaluate(at, k), 1e-13);
			EXPECT_EQ(m(i, k), buf[static_cast<size_t>(2 * i + k)]);
		}
	}
	EXPECT_EQ(buf[0], h.evaluate(a, 0));
	EXPECT_EQ(buf[8], h.evaluate(b, 0));
	// Backwards, and one point.
	h.sample(b, a, 5, buf);
	EXPECT_EQ(buf[0], h.evaluate(b, 0));
	h.sample(a, b, 1, buf);
	EXPECT_EQ(buf[1], h.evaluate(a, 1));
}

TEST(HermiteTrajectory, OneAndTwoSamples)
{
	Eigen::MatrixXd one(1, 2);
	one << 4, -1;
	const HermiteTrajectory c = fitOrDie({ 1.0 }, one);
	EXPECT_EQ(c(0.0), one.row(0).transpose());
	EXPECT_EQ(c(2.0)[1], -1);
	std::vector<double> buf(6);
	c.sample(0, 2, 3, buf);
	EXPECT_EQ(buf, (std::vector<double>{ 4, -1, 4, -1, 4, -1 }));

	Eigen::MatrixXd two(2, 1);
	two << 0, 2;
	const HermiteTrajectory line = fitOrDie({ 1.0, 2.0 }, two);
	EXPECT_NEAR(line.evaluate(1.25, 0), 0.5, 1e-15);
	EXPECT_NEAR(line.evaluate(1.5, 0), 1.0, 1e-15);
}

TEST(HermiteTrajectory, RefusesBadInput)
{
	Eigen::MatrixXd v(3, 1);
	v << 0, 1, 2;
	EXPECT_FALSE(HermiteTrajectory::fit({}, Eigen::MatrixXd(0, 1)));
	EXPECT_FALSE(HermiteTrajectory::fit({ 0, 1 }, v));               // 2 times, 3 rows
	EXPECT_FALSE(HermiteTrajectory::fit({ 0, 1, 1 }, v));            // not increasing
	EXPECT_FALSE(HermiteTrajectory::fit({ 0, 2, 1 }, v));            // backwards
	EXPECT_FALSE(HermiteTrajectory::fit({ 0, std::nan(""), 2 }, v)); // NaN time
	Eigen::MatrixXd bad = v;
	bad(1, 0) = std::numeric_limits<double>::infinity();
	Result<HermiteTrajectory> r = HermiteTrajectory::fit({ 0, 1, 2 }, bad);
	ASSERT_FALSE(r);
	EXPECT_EQ(r.error().code(), ErrorCode::InvalidArgument);
	EXPECT_NE(r.error().message().find("not finite"), std::string::npos);
}

TEST(HermiteTrajectory, FromNodesRebuildsTheSameCurve)
{
	const std::vector<double> t = jitteredTimes(15, 10);
	const HermiteTrajectory h = fitOrDie(t, randomValues(15, 3, 11));
	Result<HermiteTrajectory> back =
	        HermiteTrajectory::fromNodes(h.times(), h.values(), h.tangents());
	ASSERT_TRUE(back) << back.error().message();
	for (int s = 0; s <= 100; ++s) {
		const double at = t.front() + (t.back() - t.front()) * s / 100.0;
		EXPECT_EQ((*back)(at), h(at));
	}
	HermiteTrajectory::Matrix shortTangents = h.tangents().topRows(14);
	EXPECT_FALSE(HermiteTrajectory::fromNodes(h.times(), h.values(), shortTangents));
}

} // namespace
} // namespace th
