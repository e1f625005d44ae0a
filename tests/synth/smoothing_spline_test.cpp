#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "synth/smoothing_spline.h"

namespace th {
namespace {

constexpr double kFps = 25.0;

std::vector<double> sampled(int n, double fps, double (*f)(double))
{
	std::vector<double> y(static_cast<size_t>(n));
	for (int i = 0; i < n; ++i)
		y[static_cast<size_t>(i)] = f(i / fps);
	return y;
}

double rms(const std::vector<double> &a, const std::vector<double> &b)
{
	double s = 0;
	for (size_t i = 0; i < a.size(); ++i)
		s += (a[i] - b[i]) * (a[i] - b[i]);
	return std::sqrt(s / static_cast<double>(a.size()));
}

// A small deterministic generator (no <random>: its distributions differ between
// standard libraries).
struct Lcg {
	uint64_t state = 12345;
	double uniform()
	{
		state = state * 6364136223846793005ull + 1442695040888963407ull;
		return static_cast<double>(state >> 11) / 9007199254740992.0;
	}
};

TEST(SmoothingSpline, MatchesTheDenseSolutionOfThePenalisedProblem)
{
	for (int n : { 1, 2, 3, 4, 5, 17, 60 }) {
		Result<SmoothingSpline> s = SmoothingSpline::create(n, kFps, 3.0);
		ASSERT_TRUE(s.ok());
		Eigen::MatrixXd D = Eigen::MatrixXd::Zero(std::max(0, n - 2), n);
		for (int r = 0; r + 2 < n; ++r)
			D.row(r).segment(r, 3) << 1, -2, 1;
		const Eigen::MatrixXd A =
		        Eigen::MatrixXd::Identity(n, n) + s->lambda() * D.transpose() * D;
		Lcg rng;
		Eigen::VectorXd y(n);
		for (int i = 0; i < n; ++i)
			y[i] = rng.uniform() - 0.5;
		const Eigen::VectorXd expected = A.ldlt().solve(y);
		Eigen::VectorXd got(n);
		s->smooth(y.data(), got.data());
		EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-9) << "n = " << n;
	}
}

TEST(SmoothingSpline, WeightedSamplesSolveTheWeightedProblem)
{
	for (int n : { 1, 2, 3, 5, 40 }) {
		Lcg rng;
		std::vector<double> w(static_cast<size_t>(n));
		for (double &x : w)
			x = 0.2 + 20 * rng.uniform();
		SmoothingSpline s;
		ASSERT_TRUE(s.configure(n, kFps, 3.0, w).ok());
		Eigen::MatrixXd D = Eigen::MatrixXd::Zero(std::max(0, n - 2), n);
		for (int r = 0; r + 2 < n; ++r)
			D.row(r).segment(r, 3) << 1, -2, 1;
		const Eigen::VectorXd W = Eigen::Map<const Eigen::VectorXd>(w.data(), n);
		const Eigen::MatrixXd A =
		        Eigen::MatrixXd(W.asDiagonal()) + s.lambda() * D.transpose() * D;
		Eigen::VectorXd y(n);
		for (int i = 0; i < n; ++i)
			y[i] = rng.uniform() - 0.5;
		const Eigen::VectorXd expected = A.ldlt().solve(W.cwiseProduct(y));
		Eigen::VectorXd got(n);
		s.smooth(y.data(), got.data());
		EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-9) << "n = " << n;
	}
}

TEST(SmoothingSpline, AHeavySampleHoldsTheCurveAndReconfiguringClearsIt)
{
	// A dip of one sample in a flat signal: smoothed away at unit weights, kept
	// where that sample weighs much more than its neighbours.
	const int n = 50;
	std::vector<double> y(n, 1.0);
	y[25] = 0.0;
	std::vector<double> w(n, 1.0);
	w[25] = 100;
	SmoothingSpline s;
	std::vector<double> plain(n), held(n), again(n);
	ASSERT_TRUE(s.configure(n, kFps, 5.0).ok());
	s.smooth(y.data(), plain.data());
	ASSERT_TRUE(s.configure(n, kFps, 5.0, w).ok());
	s.smooth(y.data(), held.data());
	ASSERT_TRUE(s.configure(n, kFps, 5.0).ok());
	s.smooth(y.data(), again.data());
	EXPECT_GT(plain[25], 0.5);
	EXPECT_LT(held[25], 0.05);
	EXPECT_EQ(again, plain);
	// Unit weights given explicitly are no weights.
	ASSERT_TRUE(s.configure(n, kFps, 5.0, std::vector<double>(n, 1.0)).ok());
	s.smooth(y.data(), again.data());
	EXPECT_EQ(again, plain);
}

TEST(SmoothingSpline, LeavesStraightLinesUnchanged)
{
	Result<SmoothingSpline> s = SmoothingSpline::create(50, kFps, 1.0);
	ASSERT_TRUE(s.ok());
	std::vector<double> y = sampled(50, kFps, [](double t) { return 3.0 - 2.5 * t; });
	std::vector<double> out(y.size());
	s->smooth(y.data(), out.data());
	EXPECT_LT(rms(y, out), 1e-9);
}

TEST(SmoothingSpline, PassesThroughASlowSignal)
{
	// A 1 Hz movement under a 6 Hz cut-off: the gain there is 1 / (1 + (1/6)^4)
	// and the ends are handled without a boundary artefact.
	const int n = 100;
	Result<SmoothingSpline> s = SmoothingSpline::create(n, kFps, 6.0);
	ASSERT_TRUE(s.ok());
	std::vector<double> y =
	        sampled(n, kFps, [](double t) { return std::sin(2 * std::numbers::pi * t); });
	std::vector<double> out(y.size());
	s->smooth(y.data(), out.data());
	EXPECT_LT(rms(y, out), 0.01);
	EXPECT_GT(s->gain(1.0), 0.99);
}

TEST(SmoothingSpline, DampsNoise)
{
	const int n = 400;
	Result<SmoothingSpline> s = SmoothingSpline::create(n, kFps, 3.0);
	ASSERT_TRUE(s.ok());
	std::vector<double> clean =
	        sampled(n, kFps, [](double t) { return std::sin(2 * std::numbers::pi * 0.5 * t); });
	std::vector<double> noisy = clean;
	Lcg rng;
	for (double &v : noisy)
		v += 0.3 * (rng.uniform() - 0.5);
	std::vector<double> out(noisy.size());
	s->smooth(noisy.data(), out.data());
	// White noise of variance 0.0075 keeps only the share of its power below the
	// cut-off (about a quarter of the band): the error falls by well over half.
	EXPECT_LT(rms(out, clean), 0.5 * rms(noisy, clean));
}

TEST(SmoothingSpline, CutOffIsInHertzWhateverTheFrameRate)
{
	for (double fps : { 25.0, 30.0, 50.0, 100.0 }) {
		Result<SmoothingSpline> s = SmoothingSpline::create(10, fps, 4.0);
		ASSERT_TRUE(s.ok());
		EXPECT_NEAR(s->gain(4.0), 0.5, 1e-12) << fps;
		EXPECT_GT(s->gain(1.0), 0.99) << fps;
		EXPECT_LT(s->gain(8.0), 0.1) << fps;
	}
	// A cosine at the cut-off, far from the ends, comes out at half its amplitude.
	const int n = 400;
	Result<SmoothingSpline> s = SmoothingSpline::create(n, 50.0, 5.0);
	ASSERT_TRUE(s.ok());
	std::vector<double> y =
	        sampled(n, 50.0, [](double t) { return std::cos(2 * std::numbers::pi * 5.0 * t); });
	std::vector<double> out(y.size());
	s->smooth(y.data(), out.data());
	double peak = 0;
	for (int i = 150; i < 250; ++i)
		peak = std::max(peak, std::abs(out[static_cast<size_t>(i)]));
	EXPECT_NEAR(peak, 0.5, 0.01);
}

TEST(SmoothingSpline, SmoothsColumnsInPlaceAndReconfigures)
{
	SmoothingSpline s;
	ASSERT_TRUE(s.configure(30, kFps, 2.0).ok());
	Eigen::MatrixXd m(30, 3);
	Lcg rng;
	for (Eigen::Index i = 0; i < m.size(); ++i)
		m.data()[i] = rng.uniform();
	Eigen::MatrixXd expected = m;
	for (int c = 0; c < 3; ++c)
		s.smooth(m.col(c).data(), expected.col(c).data());
	s.smoothColumns(m);
	EXPECT_LT((m - expected).cwiseAbs().maxCoeff(), 1e-15);

	// A row-major signal read with a stride gives the same as a contiguous one.
	Eigen::Matrix<double, 30, 3, Eigen::RowMajor> rm = expected;
	std::vector<double> col(30);
	for (int i = 0; i < 30; ++i)
		col[static_cast<size_t>(i)] = rm(i, 1);
	s.smooth(col.data(), col.data());
	s.smooth(rm.data() + 1, rm.data() + 1, 3);
	for (int i = 0; i < 30; ++i)
		EXPECT_EQ(rm(i, 1), col[static_cast<size_t>(i)]);

	ASSERT_TRUE(s.configure(8, kFps, 2.0).ok());
	EXPECT_EQ(s.samples(), 8);
}

TEST(SmoothingSpline, RejectsBadArguments)
{
	EXPECT_FALSE(SmoothingSpline::create(0, kFps, 3.0).ok());
	EXPECT_FALSE(SmoothingSpline::create(10, 0.0, 3.0).ok());
	EXPECT_FALSE(SmoothingSpline::create(10, kFps, 0.0).ok());
	EXPECT_FALSE(SmoothingSpline::create(10, kFps, -1.0).ok());
	EXPECT_FALSE(SmoothingSpline::create(10, kFps, std::nan("")).ok());
	Result<SmoothingSpline> s = SmoothingSpline::create(10, kFps, 0.0);
	ASSERT_FALSE(s.ok());
	EXPECT_EQ(s.error().code(), ErrorCode::InvalidArgument);
	SmoothingSpline w;
	EXPECT_FALSE(w.configure(10, kFps, 3.0, std::vector<double>(9, 1.0)).ok());
	EXPECT_FALSE(w.configure(10, kFps, 3.0, std::vector<double>(10, 0.0)).ok());
	std::vector<double> bad(10, 1.0);
	bad[3] = std::nan("");
	EXPECT_FALSE(w.configure(10, kFps, 3.0, bad).ok());
	// Above the Nyquist frequency: the lightest smoothing, lambda = 1/16.
	EXPECT_DOUBLE_EQ(SmoothingSpline::lambdaFor(kFps, 100.0), 1.0 / 16.0);
}

} // namespace
} // namespace th
