#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <gtest/gtest.h>

#include "tracking/pca.h"

namespace th {
namespace {

constexpr double kPi = std::numbers::pi;

// n samples in d = 3 with known principal axes U and standard deviations (3, 1,
// 0.1): the scores are sinusoids over a whole period, so they are exactly
// zero-mean and uncorrelated, and the sample covariance is U diag(9, 1, 0.01) U^T
// times n / (n - 1).
struct Known {
	Eigen::Matrix3d axes;
	Eigen::Vector3d mean{ 1.0, -2.0, 5.0 };
	Eigen::Vector3d sd{ 3.0, 1.0, 0.1 };
	Eigen::MatrixXd samples;
	int n = 64;

	Known()
	{
		Eigen::Matrix3d m;
		m << 1, 2, 0, -1, 1, 1, 0.5, 0, 2;
		axes = Eigen::HouseholderQR<Eigen::Matrix3d>(m).householderQ();
		samples.resize(3, n);
		for (int k = 0; k < n; ++k) {
			const double t = 2 * kPi * k / n;
			const Eigen::Vector3d z(std::sqrt(2.0) * std::cos(t),
			                        std::sqrt(2.0) * std::sin(t),
			                        std::sqrt(2.0) * std::cos(2 * t));
			samples.col(k) = mean + axes * sd.cwiseProduct(z);
		}
	}
	double factor() const { return n / (n - 1.0); }
};

TEST(Pca, RecoversKnownComponentsAndVariances)
{
	const Known data;
	PcaOptions o;
	o.varianceShare = 1.0;
	Result<PcaBasis> pca = computePca(data.samples, o);
	ASSERT_TRUE(pca) << pca.error().message();
	ASSERT_EQ(pca->components.cols(), 3);
	EXPECT_LT((pca->mean - data.mean).norm(), 1e-12);
	for (int k = 0; k < 3; ++k) {
		EXPECT_NEAR(pca->variances[k], data.sd[k] * data.sd[k] * data.factor(), 1e-10) << k;
		// Up to sign.
		EXPECT_NEAR(std::abs(pca->components.col(k).dot(data.axes.col(k))), 1.0, 1e-10)
		        << k;
	}
	EXPECT_NEAR(pca->totalVariance, 10.01 * data.factor(), 1e-10);
	const Eigen::MatrixXd gram = pca->components.transpose() * pca->components;
	EXPECT_LT((gram - Eigen::MatrixXd::Identity(3, 3)).norm(), 1e-12);
}

TEST(Pca, KeepsTheFewestComponentsForTheShare)
{
	const Known data;
	// Shares: 9 / 10.01 = 89.9%, 10 / 10.01 = 99.9%.
	const std::pair<double, int> cases[] = { { 0.5, 1 },   { 0.899, 1 },  { 0.95, 2 },
		                                 { 0.999, 2 }, { 0.9995, 3 }, { 1.0, 3 } };
	for (const auto &[share, expected] : cases) {
		PcaOptions o;
		o.varianceShare = share;
		Result<PcaBasis> pca = computePca(data.samples, o);
		ASSERT_TRUE(pca);
		EXPECT_EQ(pca->components.cols(), expected) << "share " << share;
		EXPECT_EQ(pca->variances.size(), expected);
	}
	PcaOptions capped;
	capped.varianceShare = 1.0;
	capped.maxComponents = 2;
	Result<PcaBasis> pca = computePca(data.samples, capped);
	ASSERT_TRUE(pca);
	EXPECT_EQ(pca->components.cols(), 2);
}

TEST(Pca, NeverKeepsMoreThanTheSamplesSupport)
{
	// Three samples span at most two directions, whatever the dimension.
	Eigen::MatrixXd s(4, 3);
	s << 1, 2, 4, 0, 1, 0, 3, 3, 1, 2, 0, 1;
	PcaOptions o;
	o.varianceShare = 1.0;
	Result<PcaBasis> pca = computePca(s, o);
	ASSERT_TRUE(pca);
	EXPECT_EQ(pca->components.cols(), 2);
}

TEST(Pca, GramPathAgreesWithTheCovariancePath)
{
	// The same data once in d = 8 <= n = 10 (covariance matrix), once embedded by an
	// orthonormal map Q into d = 60 > n (Gram matrix): the variances must agree and
	// the components must be Q times the others.
	Eigen::MatrixXd small(8, 10);
	for (int i = 0; i < 8; ++i)
		for (int j = 0; j < 10; ++j)
			small(i, j) = std::sin(1.3 * i * i + 0.7 * j * j + 0.4 * i * j) * (8 - i);
	Eigen::MatrixXd m(60, 8);
	for (int i = 0; i < 60; ++i)
		for (int j = 0; j < 8; ++j)
			m(i, j) = std::cos(0.37 * i * (j + 1) + j);
	const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(m).householderQ() *
	                          Eigen::MatrixXd::Identity(60, 8);
	const Eigen::MatrixXd big = q * small;

	PcaOptions o;
	o.varianceShare = 1.0;
	Result<PcaBasis> a = computePca(small, o);
	Result<PcaBasis> b = computePca(big, o);
	ASSERT_TRUE(a && b);
	ASSERT_EQ(a->components.cols(), b->components.cols());
	EXPECT_EQ(a->components.cols(), 8); // 10 samples: 9 directions, but d = 8
	EXPECT_NEAR(a->totalVariance, b->totalVariance, 1e-9 * a->totalVariance);
	EXPECT_LT((q * a->mean - b->mean).norm(), 1e-12);
	for (Eigen::Index k = 0; k < a->components.cols(); ++k) {
		EXPECT_NEAR(a->variances[k], b->variances[k], 1e-9 * a->variances[0]) << k;
		const Eigen::VectorXd mapped = q * a->components.col(k);
		EXPECT_NEAR(std::abs(mapped.dot(b->components.col(k))), 1.0, 1e-8) << k;
	}
	// And both agree with an explicit eigen-decomposition of the 60 x 60 covariance.
	const Eigen::MatrixXd centred = big.colwise() - big.rowwise().mean();
	Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(centred * centred.transpose() / 9.0);
	for (Eigen::Index k = 0; k < b->variances.size(); ++k)
		EXPECT_NEAR(b->variances[k], eig.eigenvalues()[59 - k], 1e-9 * b->variances[0])
		        << k;
}

TEST(Pca, RefusesDegenerateInput)
{
	PcaOptions o;
	EXPECT_EQ(computePca(Eigen::MatrixXd::Ones(5, 1), o).error().code(),
	          ErrorCode::InvalidArgument);
	EXPECT_EQ(computePca(Eigen::MatrixXd::Ones(5, 4), o).error().code(),
	          ErrorCode::InvalidArgument);
	Eigen::MatrixXd varied(2, 3);
	varied << 1, 2, 3, 0, 1, 0;
	for (double share : { 0.0, -0.5, 1.5 }) {
		o.varianceShare = share;
		EXPECT_FALSE(computePca(varied, o)) << share;
	}
}

} // namespace
} // namespace th
