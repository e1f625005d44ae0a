#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/QR>
#include <gtest/gtest.h>

#include "tracking/shape_model.h"

namespace th {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kPoints = 10;
constexpr int kShapes = 16;

// Shapes made as pose_i(base + modes * b_i): two articulation modes orthogonal to
// the base's similarity directions, b_i zero-mean and uncorrelated over the set.
struct Generator {
	ShapeVector base{ 2 * kPoints };
	Eigen::MatrixXd modes{ 2 * kPoints, 2 };
	std::vector<Eigen::Vector2d> b;
	std::vector<SimilarityTransform> pose;
	std::vector<ShapeVector> shapes;

	Generator()
	{
		for (int i = 0; i < kPoints; ++i) {
			const double t = 2 * kPi * i / kPoints;
			const double r = 4 + std::sin(3 * t) + 0.5 * std::cos(5 * t);
			base[2 * i] = r * std::cos(t);
			base[2 * i + 1] = 1.3 * r * std::sin(t);
		}
		const Eigen::Vector2d c = shapeCentroid(base);
		for (int i = 0; i < kPoints; ++i) {
			base[2 * i] -= c.x();
			base[2 * i + 1] -= c.y();
		}
		Eigen::MatrixXd raw(2 * kPoints, 6);
		raw.leftCols(4) = similarityBasis();
		for (int i = 0; i < kPoints; ++i) {
			raw(2 * i, 4) = std::sin(1.7 * i);
			raw(2 * i + 1, 4) = std::cos(2.3 * i);
			raw(2 * i, 5) = (i % 3) - 1.0;
			raw(2 * i + 1, 5) = std::sin(0.9 * i * i);
		}
		const Eigen::MatrixXd q =
		        Eigen::HouseholderQR<Eigen::MatrixXd>(raw).householderQ() *
		        Eigen::MatrixXd::Identity(2 * kPoints, 6);
		modes = q.rightCols(2);
		for (int i = 0; i < kShapes; ++i) {
			const double t = 2 * kPi * i / kShapes;
			b.emplace_back(1.5 * std::cos(t), 0.6 * std::sin(t));
			pose.push_back(SimilarityTransform::fromScaleAngle(
			        20 + i, 0.05 * (i % 5) - 0.1, 100 + 3 * i, 80 - 2 * i));
			shapes.push_back(pose.back().apply(base + modes * b.back()));
		}
	}

	// Orthonormal scale, rotation and the two translations of `base`.
	Eigen::MatrixXd similarityBasis() const
	{
		Eigen::MatrixXd s(2 * kPoints, 4);
		for (int i = 0; i < kPoints; ++i) {
			s.row(2 * i) << base[2 * i], -base[2 * i + 1], 1, 0;
			s.row(2 * i + 1) << base[2 * i + 1], base[2 * i], 0, 1;
		}
		s.col(0).normalize();
		s.col(1).normalize();
		s.col(2).normalize();
		s.col(3).normalize();
		return s;
	}
};

ShapeModel trained(const Generator &g)
{
	ShapeModelOptions o;
	o.varianceShare = 0.99;
	Result<ShapeModel> m = ShapeModel::train(g.shapes, o);
	EXPECT_TRUE(m) << m.error().message();
	return m ? *m : ShapeModel{};
}

TEST(ShapeModel, TrainsTheGeneratorsModes)
{
	const Generator g;
	const ShapeModel m = trained(g);
	ASSERT_EQ(m.numPoints(), kPoints);
	ASSERT_EQ(m.numParams(), 2);
	// The mean lives in the model frame: centred, unit RMS radius.
	EXPECT_LT(shapeCentroid(m.mean()).norm(), 1e-12);
	EXPECT_NEAR(shapeRmsRadius(m.mean()), 1.0, 1e-12);
	const Eigen::MatrixXd gram = m.components().transpose() * m.components();
	EXPECT_LT((gram - Eigen::MatrixXd::Identity(2, 2)).norm(), 1e-10);
	// The model's subspace is the generator's (seen through the mean's
	// normalisation): each generator mode lies in span(mean frame, P_s).
	const SimilarityTransform toModel = alignSimilarity(g.base, m.mean());
	for (int k = 0; k < 2; ++k) {
		ShapeVector mode =
		        SimilarityTransform{ toModel.a, toModel.b, 0, 0 }.apply(g.modes.col(k));
		mode.normalize();
		const ShapeVector inSpan = m.components() * (m.components().transpose() * mode);
		EXPECT_GT(inSpan.norm(), 0.999) << "mode " << k;
	}
}

TEST(ShapeModel, ProjectRecoversShapeParametersAndPose)
{
	const Generator g;
	const ShapeModel m = trained(g);
	ASSERT_EQ(m.numParams(), 2);
	// A shape the model can represent exactly: project() must give back its b_s and pose.
	const Eigen::Vector2d bs(0.12, -0.07);
	const SimilarityTransform pose = SimilarityTransform::fromScaleAngle(35, 0.3, 50, 60);
	const ShapeVector x = m.instance(bs, pose);
	Eigen::VectorXd b;
	SimilarityTransform p;
	m.project(x, b, p);
	ASSERT_EQ(b.size(), 2);
	EXPECT_NEAR(b[0], bs[0], 1e-6);
	EXPECT_NEAR(b[1], bs[1], 1e-6);
	EXPECT_NEAR(p.scale(), 35, 1e-4);
	EXPECT_NEAR(p.angle(), 0.3, 1e-6);
	EXPECT_NEAR(p.tx, 50, 1e-4);
	EXPECT_NEAR(p.ty, 60, 1e-4);
	EXPECT_LT((m.instance(b, p) - x).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(ShapeModel, TrainingShapesRoundTripAndKeepTheirPoses)
{
	const Generator g;
	const ShapeModel m = trained(g);
	std::vector<Eigen::VectorXd> bs(kShapes);
	std::vector<SimilarityTransform> poses(kShapes);
	for (int i = 0; i < kShapes; ++i) {
		m.project(g.shapes[static_cast<size_t>(i)], bs[static_cast<size_t>(i)],
		          poses[static_cast<size_t>(i)]);
		const ShapeVector back =
		        m.instance(bs[static_cast<size_t>(i)], poses[static_cast<size_t>(i)]);
		// Pixels; the shapes are 80 to 170 pixels across.
		EXPECT_LT((back - g.shapes[static_cast<size_t>(i)]).cwiseAbs().maxCoeff(), 0.05)
		        << i;
	}
	// Poses relative to the first shape's are the generator's.
	const SimilarityTransform first = poses[0].inverse(), genFirst = g.pose[0].inverse();
	for (int i = 1; i < kShapes; ++i) {
		const SimilarityTransform rel = poses[static_cast<size_t>(i)].compose(first);
		const SimilarityTransform genRel = g.pose[static_cast<size_t>(i)].compose(genFirst);
		EXPECT_NEAR(rel.scale() / genRel.scale(), 1.0, 2e-3) << i;
		EXPECT_NEAR(rel.angle(), genRel.angle(), 2e-3) << i;
	}
	// b_s is a linear function of the generator's b (the modes are recovered up to
	// a rotation within their plane and the model frame's scale).
	Eigen::MatrixXd gen(kShapes, 3), model(kShapes, 2);
	for (int i = 0; i < kShapes; ++i) {
		gen.row(i) << g.b[static_cast<size_t>(i)].transpose(), 1;
		model.row(i) = bs[static_cast<size_t>(i)].transpose();
	}
	const Eigen::MatrixXd fit = gen.colPivHouseholderQr().solve(model);
	const double rms = std::sqrt((gen * fit - model).squaredNorm() / model.size());
	EXPECT_LT(rms, 1e-3 * std::sqrt(model.squaredNorm() / model.size()));
}

TEST(ShapeModel, MahalanobisDistanceIsInStandardDeviations)
{
	const Generator g;
	const ShapeModel m = trained(g);
	Eigen::VectorXd b = Eigen::VectorXd::Zero(m.numParams());
	EXPECT_EQ(m.mahalanobis2(b), 0);
	b[0] = 2 * std::sqrt(m.variances()[0]);
	EXPECT_NEAR(m.mahalanobis2(b), 4, 1e-12);
	b[1] = -std::sqrt(m.variances()[1]);
	EXPECT_NEAR(m.mahalanobis2(b), 5, 1e-12);
}

TEST(ShapeModel, ClampsParamsModeByModeInStandardDeviations)
{
	const Generator g;
	const ShapeModel m = trained(g);
	Eigen::VectorXd b = Eigen::VectorXd::Zero(m.numParams());
	const double sd0 = std::sqrt(m.variances()[0]), sd1 = std::sqrt(m.variances()[1]);
	b[0] = 5 * sd0;
	b[1] = -2 * sd1;
	m.clampParams(b);
	EXPECT_NEAR(b[0], kShapeLimitSds * sd0, 1e-12);
	EXPECT_NEAR(b[1], -2 * sd1, 1e-12);
	b[1] = -5 * sd1;
	m.clampParams(b, 1.5);
	EXPECT_NEAR(b[0], 1.5 * sd0, 1e-12);
	EXPECT_NEAR(b[1], -1.5 * sd1, 1e-12);
}

TEST(ShapeModel, TrainedModesKeepTheLimitTheyWereTrainedWith)
{
	const Generator g;
	ShapeModelOptions o;
	o.varianceShare = 0.999;
	o.maxComponents = 2;
	o.limitSds = 5;
	Result<ShapeModel> m = ShapeModel::train(g.shapes, o);
	ASSERT_TRUE(m) << m.error().message();
	ASSERT_EQ(m->limits().size(), 2);
	EXPECT_EQ(m->limits()[0], 5);
	EXPECT_EQ(m->limits()[1], 5);
	// The fitters' box is now ±5 deviations: 4 stays, 7 is brought back to 5.
	const double sd0 = std::sqrt(m->variances()[0]), sd1 = std::sqrt(m->variances()[1]);
	Eigen::VectorXd b(2);
	b << 4 * sd0, -7 * sd1;
	m->clampParams(b);
	EXPECT_NEAR(b[0], 4 * sd0, 1e-12);
	EXPECT_NEAR(b[1], -5 * sd1, 1e-12);
	// A mode added afterwards goes as far as its direction and no further,
	// whatever the trained modes' limit.
	ShapeVector d = ShapeVector::Zero(2 * kPoints);
	d[2] = 0.2;
	d[9] = -0.1;
	ASSERT_TRUE(m->addMode(d, 2));
	ASSERT_EQ(m->limits().size(), 3);
	EXPECT_EQ(m->limits()[2], 2);
	Eigen::VectorXd c = Eigen::VectorXd::Zero(3);
	c[2] = 10 * std::sqrt(m->variances()[2]);
	m->clampParams(c);
	EXPECT_NEAR(c[2], 2 * std::sqrt(m->variances()[2]), 1e-12);
	// A limit wider than a model may hold is refused; the same mode within it
	// is not.
	const ShapeVector e = d * 0.5 + ShapeVector::Unit(2 * kPoints, 5);
	EXPECT_FALSE(m->addMode(e, kMaxShapeLimitSds * 2));
	EXPECT_EQ(m->numParams(), 3);
	EXPECT_TRUE(m->addMode(e, 4));
	EXPECT_EQ(m->limits()[3], 4);
	// The paper's box by default.
	EXPECT_EQ(trained(g).limits()[0], kShapeLimitSds);
}

TEST(ShapeModel, RefusesLimitsOutOfRange)
{
	const Generator g;
	for (const double bad : { 0.0, -1.0, kMaxShapeLimitSds * 2, std::nan("") }) {
		ShapeModelOptions o;
		o.limitSds = bad;
		Result<ShapeModel> m = ShapeModel::train(g.shapes, o);
		ASSERT_FALSE(m) << bad;
		EXPECT_NE(m.error().message().find("limit"), std::string::npos)
		        << m.error().message();
	}
	ShapeModel m = trained(g);
	const Eigen::VectorXd before = m.limits();
	EXPECT_FALSE(m.setLimits(Eigen::VectorXd::Constant(m.numParams() + 1, 4)));
	EXPECT_FALSE(m.setLimits(Eigen::VectorXd::Constant(m.numParams(), 0)));
	EXPECT_FALSE(m.setLimits(Eigen::VectorXd::Constant(m.numParams(), 1000)));
	Eigen::VectorXd lastBad = Eigen::VectorXd::Constant(m.numParams(), 4);
	lastBad[lastBad.size() - 1] = -1;
	EXPECT_FALSE(m.setLimits(lastBad));
	EXPECT_EQ(m.limits(), before); // nothing changed by a refusal
	EXPECT_TRUE(m.setLimits(Eigen::VectorXd::Constant(m.numParams(), 4)));
	EXPECT_EQ(m.limits()[1], 4);
}

TEST(ShapeModel, AnAddedModeIsOrthogonalAndReachesItsDirectionAtTheLimit)
{
	const Generator g;
	ShapeModel m = trained(g);
	ASSERT_EQ(m.numParams(), 2);
	// A direction the training shapes never took, with some pose and some of
	// the trained modes mixed in.
	ShapeVector d = ShapeVector::Zero(2 * kPoints);
	d[2] = 0.2;
	d[3] = -0.1;
	d[9] = 0.15;
	const ShapeVector mixed = d + 0.05 * m.mean() + 0.3 * m.components().col(0);
	ASSERT_TRUE(m.addMode(mixed));
	ASSERT_EQ(m.numParams(), 3);
	const Eigen::MatrixXd gram = m.components().transpose() * m.components();
	EXPECT_LT((gram - Eigen::MatrixXd::Identity(3, 3)).norm(), 1e-10);
	// Orthogonal to pose too: to the mean (scale) and to the translations.
	const ShapeVector added = m.components().col(2);
	EXPECT_LT(std::abs(added.dot(m.mean())), 1e-10);
	double sx = 0, sy = 0;
	for (int i = 0; i < kPoints; ++i) {
		sx += added[2 * i];
		sy += added[2 * i + 1];
	}
	EXPECT_LT(std::abs(sx) + std::abs(sy), 1e-10);
	// kShapeLimitSds deviations of the new mode are the part of the direction
	// the others did not hold.
	const double reach = kShapeLimitSds * std::sqrt(m.variances()[2]);
	EXPECT_NEAR(reach, std::abs(added.dot(mixed)), 1e-10);
	// The earlier modes are kept as they were.
	const ShapeModel before = trained(g);
	EXPECT_LT((m.components().leftCols(2) - before.components()).norm(), 1e-12);
	EXPECT_DOUBLE_EQ(m.variances()[0], before.variances()[0]);
	// A shape along it is now reached by project(), within the limit.
	const ShapeVector target = SimilarityTransform::fromScaleAngle(30, 0.2, 40, 50)
	                                   .apply(m.mean() + 0.5 * reach * added);
	Eigen::VectorXd b;
	SimilarityTransform pose;
	m.project(target, b, pose);
	EXPECT_NEAR(b[2], 0.5 * reach, 1e-6);
	EXPECT_LT((m.instance(b, pose) - target).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(ShapeModel, RefusesAModeItAlreadyHas)
{
	const Generator g;
	ShapeModel m = trained(g);
	EXPECT_FALSE(m.addMode(m.components().col(1)));
	EXPECT_FALSE(m.addMode(2.0 * m.mean())); // a change of scale is pose
	ShapeVector shift = ShapeVector::Zero(2 * kPoints);
	for (int i = 0; i < kPoints; ++i)
		shift[2 * i + 1] = 1; // a translation
	EXPECT_FALSE(m.addMode(shift));
	ShapeVector one = ShapeVector::Zero(2 * kPoints);
	one[2] = 1;
	EXPECT_FALSE(m.addMode(ShapeVector::Ones(4))); // the wrong size
	EXPECT_FALSE(m.addMode(one, 0));               // no deviation
	EXPECT_EQ(m.numParams(), 2);
}

TEST(ShapeModel, RefusesBadTrainingSets)
{
	const Generator g;
	std::vector<ShapeVector> two(g.shapes.begin(), g.shapes.begin() + 2);
	Result<ShapeModel> r = ShapeModel::train(two);
	ASSERT_FALSE(r);
	EXPECT_EQ(r.error().code(), ErrorCode::InvalidArgument);
	EXPECT_NE(r.error().message().find("at least 3"), std::string::npos) << r.error().message();

	std::vector<ShapeVector> mixed = g.shapes;
	mixed[5] = mixed[5].head(2 * kPoints - 2).eval(); // (eval: no aliasing)
	r = ShapeModel::train(mixed);
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("training shape 5 has 9 points"), std::string::npos)
	        << r.error().message();

	std::vector<ShapeVector> collapsed = g.shapes;
	collapsed[2].setConstant(7);
	EXPECT_FALSE(ShapeModel::train(collapsed));
	std::vector<ShapeVector> nan = g.shapes;
	nan[3][4] = std::numeric_limits<double>::quiet_NaN();
	EXPECT_FALSE(ShapeModel::train(nan));
	std::vector<ShapeVector> tiny(4, ShapeVector::Ones(4));
	EXPECT_FALSE(ShapeModel::train(tiny));
	// The same shape again and again has no modes to learn.
	std::vector<ShapeVector> same(5, g.shapes[0]);
	EXPECT_FALSE(ShapeModel::train(same));
}

TEST(ShapeModel, FromPartsValidatesSizes)
{
	const Generator g;
	const ShapeModel m = trained(g);
	EXPECT_TRUE(ShapeModel::fromParts(m.mean(), m.components(), m.variances()));
	EXPECT_FALSE(ShapeModel::fromParts(m.mean().head(2 * kPoints - 1), m.components(),
	                                   m.variances()));
	EXPECT_FALSE(ShapeModel::fromParts(m.mean(), m.components(), m.variances().head(1)));
	EXPECT_FALSE(ShapeModel::fromParts(m.mean(), Eigen::MatrixXd(2 * kPoints, 0),
	                                   Eigen::VectorXd()));
	Eigen::MatrixXd bad = m.components();
	bad(0, 0) = std::numeric_limits<double>::infinity();
	Result<ShapeModel> r = ShapeModel::fromParts(m.mean(), bad, m.variances());
	ASSERT_FALSE(r);
	EXPECT_EQ(r.error().code(), ErrorCode::Corrupt);
}

} // namespace
} // namespace th
