#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "tracking/similarity_transform.h"

namespace th {
namespace {

constexpr double kPi = std::numbers::pi;

ShapeVector irregularShape()
{
	ShapeVector s(12);
	s << 3.0, -1.0, 7.5, 2.0, 4.0, 9.0, -2.0, 6.5, -4.0, 1.0, 0.5, 0.25;
	return s;
}

void expectNear(const ShapeVector &a, const ShapeVector &b, double tol)
{
	ASSERT_EQ(a.size(), b.size());
	EXPECT_LT((a - b).cwiseAbs().maxCoeff(), tol)
	        << "a = " << a.transpose() << "\nb = " << b.transpose();
}

TEST(SimilarityTransform, ScaleAndAngleRoundTrip)
{
	const SimilarityTransform s = SimilarityTransform::fromScaleAngle(2.5, 0.7, -3, 4);
	EXPECT_NEAR(s.scale(), 2.5, 1e-12);
	EXPECT_NEAR(s.angle(), 0.7, 1e-12);
	EXPECT_EQ(s.tx, -3);
	EXPECT_EQ(s.ty, 4);
	const SimilarityTransform identity;
	EXPECT_EQ(identity.scale(), 1);
	EXPECT_EQ(identity.angle(), 0);
}

TEST(SimilarityTransform, ApplyMatchesTheMatrixForm)
{
	const double scale = 1.5, angle = kPi / 6;
	const SimilarityTransform s = SimilarityTransform::fromScaleAngle(scale, angle, 10, -20);
	const ShapeVector x = irregularShape();
	const ShapeVector y = s.apply(x);
	for (int i = 0; i < 6; ++i) {
		const double px = x[2 * i], py = x[2 * i + 1];
		EXPECT_NEAR(y[2 * i], scale * (std::cos(angle) * px - std::sin(angle) * py) + 10,
		            1e-12);
		EXPECT_NEAR(y[2 * i + 1],
		            scale * (std::sin(angle) * px + std::cos(angle) * py) - 20, 1e-12);
	}
	// The raw-pointer overload agrees and may work in place.
	ShapeVector z = x;
	s.apply(z.data(), z.data(), 6);
	expectNear(z, y, 1e-15);
}

TEST(SimilarityTransform, InverseUndoesApply)
{
	const SimilarityTransform s = SimilarityTransform::fromScaleAngle(0.8, -2.0, 5.5, 7.25);
	const ShapeVector x = irregularShape();
	expectNear(s.inverse().apply(s.apply(x)), x, 1e-12);
	expectNear(s.apply(s.inverse().apply(x)), x, 1e-12);
	const SimilarityTransform id = s.compose(s.inverse());
	EXPECT_NEAR(id.a, 0, 1e-12);
	EXPECT_NEAR(id.b, 0, 1e-12);
	EXPECT_NEAR(id.tx, 0, 1e-12);
	EXPECT_NEAR(id.ty, 0, 1e-12);
	EXPECT_NEAR(s.inverse().scale(), 1 / 0.8, 1e-12);
	EXPECT_NEAR(s.inverse().angle(), 2.0, 1e-12);
}

TEST(SimilarityTransform, ComposeAppliesRightThenLeft)
{
	const SimilarityTransform s1 = SimilarityTransform::fromScaleAngle(1.2, 0.3, 1, 2);
	const SimilarityTransform s2 = SimilarityTransform::fromScaleAngle(0.5, 1.1, -4, 3);
	const ShapeVector x = irregularShape();
	expectNear(s1.compose(s2).apply(x), s1.apply(s2.apply(x)), 1e-12);
	expectNear(s2.compose(s1).apply(x), s2.apply(s1.apply(x)), 1e-12);
	// Scales multiply and angles add.
	EXPECT_NEAR(s1.compose(s2).scale(), 0.6, 1e-12);
	EXPECT_NEAR(s1.compose(s2).angle(), 1.4, 1e-12);
	// Associativity.
	const SimilarityTransform s3 = SimilarityTransform::fromScaleAngle(3, -0.4, 0, 9);
	expectNear(s1.compose(s2).compose(s3).apply(x), s1.compose(s2.compose(s3)).apply(x), 1e-11);
}

TEST(SimilarityTransform, AlignRecoversAKnownTransformExactly)
{
	const ShapeVector x = irregularShape();
	for (double angle : { 0.0, 0.4, -2.5, kPi }) {
		const SimilarityTransform t =
		        SimilarityTransform::fromScaleAngle(3.7, angle, -12.5, 40);
		const SimilarityTransform s = alignSimilarity(x, t.apply(x));
		EXPECT_NEAR(s.a, t.a, 1e-12) << angle;
		EXPECT_NEAR(s.b, t.b, 1e-12) << angle;
		EXPECT_NEAR(s.tx, t.tx, 1e-11) << angle;
		EXPECT_NEAR(s.ty, t.ty, 1e-11) << angle;
	}
}

TEST(SimilarityTransform, AlignIsTheLeastSquaresFit)
{
	// With noise the fit is no longer exact, but no small change of it does better.
	const ShapeVector x = irregularShape();
	ShapeVector y = SimilarityTransform::fromScaleAngle(2, 0.5, 3, -1).apply(x);
	const double noise[12] = { 0.1, -0.2,  0.05,  0.3, -0.1, 0.0,
		                   0.2, -0.15, -0.05, 0.1, 0.0,  -0.25 };
	for (int i = 0; i < 12; ++i)
		y[i] += noise[i];
	const SimilarityTransform s = alignSimilarity(x, y);
	const double best = (s.apply(x) - y).squaredNorm();
	for (int k = 0; k < 4; ++k)
		for (double d : { -1e-4, 1e-4 }) {
			SimilarityTransform t = s;
			(k == 0 ? t.a : k == 1 ? t.b : k == 2 ? t.tx : t.ty) += d;
			EXPECT_GT((t.apply(x) - y).squaredNorm(), best);
		}
}

TEST(SimilarityTransform, AlignOfADegenerateShapeIsTheIdentity)
{
	ShapeVector point(6);
	point << 1, 1, 1, 1, 1, 1;
	const SimilarityTransform s = alignSimilarity(point, irregularShape().head(6));
	EXPECT_EQ(s.a, 0);
	EXPECT_EQ(s.b, 0);
	EXPECT_EQ(s.tx, 0);
	EXPECT_EQ(s.ty, 0);
}

TEST(SimilarityTransform, CentroidAndRmsRadius)
{
	ShapeVector square(8);
	square << 1, 1, 3, 1, 3, 3, 1, 3;
	const Eigen::Vector2d c = shapeCentroid(square);
	EXPECT_DOUBLE_EQ(c.x(), 2);
	EXPECT_DOUBLE_EQ(c.y(), 2);
	EXPECT_DOUBLE_EQ(shapeRmsRadius(square), std::sqrt(2.0));
	EXPECT_NEAR(shapeRmsRadius(SimilarityTransform::fromScaleAngle(4, 1, 7, 7).apply(square)),
	            4 * std::sqrt(2.0), 1e-12);
}

} // namespace
} // namespace th
