#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "synthetic_face.h"
#include "tracking/aam_fitter.h"
#include "tracking/alternating_ic.h"
#include "tracking/fit_features.h"
#include "tracking/map_project_out_ic.h"
#include "tracking/project_out_ic.h"
#include "tracking/robust_project_out_ic.h"

namespace th {
namespace {

// A face the model was not trained on, inside the training ranges.
test::FaceParams unseenFace()
{
	test::FaceParams p;
	p.mouthOpen = 0.45;
	p.mouthWidth = 0.4;
	p.brow = -0.3;
	p.scale = 24.5;
	p.angle = 0.02;
	p.cx = 81;
	p.cy = 78.5;
	p.gain = 0.97;
	return p;
}

// The tests' standard perturbation: 5% scale, 3 degrees, (3, -2) pixels.
ShapeVector perturbed(const ShapeVector &truth, int sign = 1)
{
	return test::perturb(truth, sign > 0 ? 1.05 : 0.95, 3.0 * sign, 3.0 * sign, -2.0 * sign);
}

// `algo` fits the unseen face from the standard perturbation both ways, to
// within a quarter pixel; `afterEach` checks more after each fit.
template <class Algorithm, class Check>
void convergesOnTheUnseenFace(Algorithm &algo, Check afterEach)
{
	const test::FaceParams p = unseenFace();
	cv::Mat grey;
	toGreyFloat(test::renderFace(p), grey);
	const ShapeVector truth = test::faceLandmarks(p);
	for (int sign : { 1, -1 }) {
		ShapeVector shape = perturbed(truth, sign);
		const LevelFit f = algo.fit(grey, shape, 30, 0.01);
		EXPECT_TRUE(f.converged) << sign;
		EXPECT_LT(test::rmsPointError(shape, truth), 0.25) << sign;
		afterEach();
	}
}

// Each fitting algorithm on the finest level of `m` fits `features` (what the
// level's models see) from the standard perturbation both ways to within a
// quarter pixel, taking and returning the landmarks alone, and its residual is
// lower at the truth than at the perturbation.
void everyAlgorithmConverges(const FaceModel &m, const cv::Mat &features, const ShapeVector &truth)
{
	const FitLevel &level = m.fitLevels()[0];
	ProjectOutInverseCompositional po(m.shape(), level);
	MapProjectOutInverseCompositional map(m.priorShape(), level);
	RobustProjectOutInverseCompositional robust(m.shape(), level);
	AlternatingInverseCompositional alternating(m.shape(), level);
	for (FittingAlgorithm *algo :
	     std::initializer_list<FittingAlgorithm *>{ &po, &map, &robust, &alternating }) {
		for (int sign : { 1, -1 }) {
			ShapeVector shape = perturbed(truth, sign);
			const LevelFit f = algo->fit(features, shape, 30, 0.01);
			ASSERT_EQ(shape.size(), truth.size());
			EXPECT_TRUE(f.converged) << algo->name() << " " << sign;
			EXPECT_LT(test::rmsPointError(shape, truth), 0.25)
			        << algo->name() << " " << sign;
		}
		EXPECT_LT(algo->residual(features, truth),
		          algo->residual(features, perturbed(truth, 1)))
		        << algo->name();
	}
}

TEST(ProjectOutInverseCompositional, ResidualIsLowestAtTheTruth)
{
	const FaceModel &m = test::syntheticModel();
	const FitLevel &level = m.fitLevels()[0];
	ProjectOutInverseCompositional algo(m.shape(), level);
	EXPECT_EQ(algo.numParams(), 4 + m.shape().numParams());
	const test::FaceParams p = unseenFace();
	cv::Mat grey;
	toGreyFloat(test::renderFace(p), grey);
	const ShapeVector truth = test::faceLandmarks(p);
	const double atTruth = algo.residual(grey, truth);
	EXPECT_GT(atTruth, 0);
	// About what the model leaves on an unseen face (leave-one-out at training).
	EXPECT_LT(atTruth, 3 * level.residualScale);
	for (int sign : { 1, -1 })
		EXPECT_GT(algo.residual(grey, perturbed(truth, sign)), 2 * atTruth) << sign;
	EXPECT_GT(algo.residual(grey, test::perturb(truth, 1, 0, 1, 0)), atTruth);
}

TEST(ProjectOutInverseCompositional, ConvergesOnOneLevel)
{
	const FaceModel &m = test::syntheticModel();
	ProjectOutInverseCompositional algo(m.shape(), m.fitLevels()[0]);
	const test::FaceParams p = unseenFace();
	cv::Mat grey;
	toGreyFloat(test::renderFace(p), grey);
	const ShapeVector truth = test::faceLandmarks(p);
	for (int sign : { 1, -1 }) {
		ShapeVector shape = perturbed(truth, sign);
		ASSERT_GT(test::rmsPointError(shape, truth), 3);
		const LevelFit f = algo.fit(grey, shape, 30, 0.01);
		EXPECT_TRUE(f.converged) << sign;
		EXPECT_GT(f.iterations, 1);
		EXPECT_LT(test::rmsPointError(shape, truth), 0.25) << sign;
		// Measured at the last warp, less than the tolerance (0.01 px) from the
		// returned shape: equal to a small fraction of itself.
		EXPECT_NEAR(f.residual, algo.residual(grey, shape), 2e-3 * f.residual);
		EXPECT_LT(f.residual, algo.residual(grey, perturbed(truth, sign)));
	}
}

TEST(ProjectOutInverseCompositional, StaysAtTheTruth)
{
	const FaceModel &m = test::syntheticModel();
	ProjectOutInverseCompositional algo(m.shape(), m.fitLevels()[0]);
	const test::FaceSet set = test::trainingFaces(3);
	cv::Mat grey;
	toGreyFloat(set.images[1], grey);
	ShapeVector shape = set.shapes[1];
	const LevelFit f = algo.fit(grey, shape, 10, 0.01);
	EXPECT_TRUE(f.converged);
	EXPECT_LT(test::rmsPointError(shape, set.shapes[1]), 0.25);
}

TEST(ProjectOutInverseCompositional, IsBlindToGainAndBias)
{
	// Gain and bias are projected out: a brighter, contrastier image fits the same.
	const FaceModel &m = test::syntheticModel();
	ProjectOutInverseCompositional algo(m.shape(), m.fitLevels()[0]);
	const test::FaceParams p = unseenFace();
	cv::Mat grey, brighter;
	toGreyFloat(test::renderFace(p), grey);
	brighter = grey * 1.3 + 20;
	const ShapeVector truth = test::faceLandmarks(p);
	EXPECT_NEAR(algo.residual(brighter, truth), 1.3 * algo.residual(grey, truth), 1e-3);
	ShapeVector a = perturbed(truth), b = perturbed(truth);
	algo.fit(grey, a, 30, 0.01);
	algo.fit(brighter, b, 30, 0.01);
	EXPECT_LT(test::rmsPointError(a, b), 0.05);
}

// A model of the synthetic training faces with options of its own.
FaceModel trainedSynthetic(const FaceModelOptions &options, const char *what)
{
	const test::FaceSet set = test::trainingFaces();
	Result<FaceModel> m = FaceModel::train(set.images, set.shapes, options);
	if (!m)
		throw std::runtime_error(std::string(what) + ": " + m.error().message());
	return std::move(*m);
}

// The synthetic model without the ring outside the outline: the robust norm's
// own tests. (With the ring, the occluded face below ends 2.1 px from the truth
// under the robust norm and 0.83 under project-out; docs/tracking.md.) Its
// grey models keep 95% of the variance, the default the robust norm was
// measured with: at 99% they explain the synthetic training faces so well that
// the residual scale the norm's threshold is relative to (a mean over the face)
// falls below the clean unseen face's worst triangle, which then weighs 0.77.
const FaceModel &ringlessModel()
{
	static const FaceModel model = [] {
		FaceModelOptions o = test::syntheticModelOptions();
		o.fitBorder = 0;
		o.fitAppearance.varianceShare = 0.95;
		return trainedSynthetic(o, "ringless model");
	}();
	return model;
}

TEST(RobustProjectOutInverseCompositional, ConvergesLikeProjectOutOnACleanFace)
{
	const FaceModel &m = ringlessModel();
	RobustProjectOutInverseCompositional algo(m.shape(), m.fitLevels()[0]);
	convergesOnTheUnseenFace(algo, [&] {
		// A face the model explains: every triangle weighs fully.
		for (double w : algo.triangleWeights())
			EXPECT_DOUBLE_EQ(w, 1.0);
	});
}

TEST(RobustProjectOutInverseCompositional, AnOccludedPatchWeighsLessAndPullsLess)
{
	const FaceModel &m = ringlessModel();
	const FitLevel &level = m.fitLevels()[0];
	const test::FaceParams p = unseenFace();
	cv::Mat image = test::renderFace(p);
	const ShapeVector truth = test::faceLandmarks(p);
	// A bright block over one side of the face, as a hand would be.
	const Eigen::Vector2d c = shapeCentroid(truth);
	cv::rectangle(image,
	              cv::Rect(static_cast<int>(c.x()), static_cast<int>(c.y()) - 12, 14, 14),
	              cv::Scalar(255, 255, 255), cv::FILLED);
	cv::Mat grey;
	toGreyFloat(image, grey);
	ProjectOutInverseCompositional plain(m.shape(), level);
	RobustProjectOutInverseCompositional robust(m.shape(), level);
	ShapeVector a = perturbed(truth), b = perturbed(truth);
	plain.fit(grey, a, 30, 0.01);
	robust.fit(grey, b, 30, 0.01);
	const std::vector<double> &w = robust.triangleWeights();
	EXPECT_LT(*std::min_element(w.begin(), w.end()), 0.5);
	const double plainError = test::rmsPointError(a, truth);
	const double robustError = test::rmsPointError(b, truth);
	std::printf("occluded face: project-out %.3f px, robust %.3f px from the truth\n",
	            plainError, robustError);
	EXPECT_LT(robustError, 0.75 * plainError);
}

// The synthetic model with the fitter on image gradient orientations.
const FaceModel &gradientOrientationModel()
{
	static const FaceModel model = [] {
		FaceModelOptions o = test::syntheticModelOptions();
		o.fitFeatures.kind = FitFeatureKind::GradientOrientations;
		return trainedSynthetic(o, "IGO model");
	}();
	return model;
}

TEST(GradientOrientationFeatures, EveryAlgorithmConvergesOnAnUnseenFace)
{
	const FaceModel &m = gradientOrientationModel();
	const FitLevel &level = m.fitLevels()[0];
	ASSERT_EQ(level.grey.channels(), 2);
	ASSERT_EQ(level.grey.mean().size(), 2 * level.warp.numPixels());
	// The algorithms see the features, not the grey image.
	const test::FaceParams p = unseenFace();
	cv::Mat grey;
	toGreyFloat(test::renderFace(p), grey);
	FitFeatureExtractor extractor;
	const cv::Mat &igo = extractor.compute(m.fitFeatures(), grey);
	ASSERT_EQ(igo.type(), CV_32FC2);
	const ShapeVector truth = test::faceLandmarks(p);
	everyAlgorithmConverges(m, igo, truth);
	// The driver computes them itself, level by level.
	AamFitter fitter(m);
	fitter.setImage(test::renderFace(p));
	EXPECT_EQ(fitter.levelFeatures(0).type(), CV_32FC2);
	EXPECT_EQ(fitter.levelImage(0).type(), CV_32FC1);
	FitResult r;
	fitter.fit(perturbed(truth, 1), FitOptions{}, r);
	EXPECT_LT(test::rmsPointError(r.shape, truth), 0.25);
}

// The default model has a ring outside the outline in the fitter's mesh.
TEST(FitBorder, EveryAlgorithmConvergesOnAnUnseenFace)
{
	const FaceModel &m = test::syntheticModel();
	const FitLevel &level = m.fitLevels()[0];
	ASSERT_FALSE(level.border.empty());
	const test::FaceParams p = unseenFace();
	cv::Mat grey;
	toGreyFloat(test::renderFace(p), grey);
	const ShapeVector truth = test::faceLandmarks(p);
	everyAlgorithmConverges(m, grey, truth);
	AamFitter fitter(m);
	fitter.setImage(test::renderFace(p));
	FitResult r;
	fitter.fit(perturbed(truth, 1), FitOptions{}, r);
	EXPECT_LT(test::rmsPointError(r.shape, truth), 0.25);
}

TEST(AlternatingInverseCompositional, ConvergesOnAnUnseenFace)
{
	const FaceModel &m = test::syntheticModel();
	AlternatingInverseCompositional algo(m.shape(), m.fitLevels()[0]);
	convergesOnTheUnseenFace(algo, [] {});
}

// Both algorithms minimise the same error, |I(W) - A0|^2 with the appearance
// subspace projected out. Where the appearance modes are small beside the
// mean (as on the synthetic face, even at the edge of its training ranges),
// the mean's gradient is nearly the template's, and both end at the same place.
TEST(AlternatingInverseCompositional, EndsWhereProjectOutDoesWhenTheMeanExplainsTheFace)
{
	const FaceModel &m = test::syntheticModel();
	const FitLevel &level = m.fitLevels()[0];
	test::FaceParams p = unseenFace();
	p.mouthOpen = 0.95;
	p.brow = 0.9;
	p.gain = 0.8;
	cv::Mat grey;
	toGreyFloat(test::renderFace(p), grey);
	const ShapeVector truth = test::faceLandmarks(p);
	ProjectOutInverseCompositional plain(m.shape(), level);
	AlternatingInverseCompositional alternating(m.shape(), level);
	for (int sign : { 1, -1 }) {
		ShapeVector a = perturbed(truth, sign), b = perturbed(truth, sign);
		const LevelFit fa = plain.fit(grey, a, 60, 0.001);
		const LevelFit fb = alternating.fit(grey, b, 60, 0.001);
		EXPECT_TRUE(fb.converged) << sign;
		EXPECT_LT(test::rmsPointError(a, b), 0.05) << sign;
		EXPECT_NEAR(fb.residual, fa.residual, 0.01 * fa.residual) << sign;
	}
}

// b_s of `shape` on `model`, in standard deviations of each mode.
Eigen::VectorXd deviations(const ShapeModel &model, const ShapeVector &shape)
{
	Eigen::VectorXd bs;
	SimilarityTransform pose;
	model.project(shape, bs, pose);
	return bs.array() / model.variances().array().sqrt();
}

TEST(MapProjectOutInverseCompositional, ConvergesOnAnUnseenFace)
{
	const FaceModel &m = test::syntheticModel();
	MapProjectOutInverseCompositional algo(m.priorShape(), m.fitLevels()[0]);
	EXPECT_EQ(algo.numParams(), 4 + m.priorShape().numParams());
	EXPECT_EQ(algo.weight(), kShapePriorWeight);
	convergesOnTheUnseenFace(algo, [] {});
}

// With a vanishing weight the MAP step (its own Hessian, update and pull, all
// computed) is project-out's.
TEST(MapProjectOutInverseCompositional, WithAVanishingPriorStepsAsProjectOut)
{
	const FaceModel &m = test::syntheticModel();
	const FitLevel &level = m.fitLevels()[0];
	MapProjectOutInverseCompositional map(m.shape(), level, 1e-9);
	ProjectOutInverseCompositional plain(m.shape(), level);
	const test::FaceParams p = unseenFace();
	cv::Mat grey;
	toGreyFloat(test::renderFace(p), grey);
	ShapeVector a = perturbed(test::faceLandmarks(p)), b = a;
	const LevelFit fa = map.fit(grey, a, 30, 0.01);
	const LevelFit fb = plain.fit(grey, b, 30, 0.01);
	EXPECT_EQ(fa.iterations, fb.iterations);
	EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-3);
}

// The prior pulls each shape parameter towards the mean shape as hard as its
// weight says: a heavy one holds a wide-open mouth near the mean, the default
// lets the image have it, and neither moves the pose off the face.
TEST(MapProjectOutInverseCompositional, APriorHoldsTheShapeTowardsTheMean)
{
	const FaceModel &m = test::syntheticModel();
	const FitLevel &level = m.fitLevels()[0];
	test::FaceParams p = unseenFace();
	p.mouthOpen = 0.95;
	cv::Mat grey;
	toGreyFloat(test::renderFace(p), grey);
	const ShapeVector truth = test::faceLandmarks(p);
	const ShapeModel &shape = m.priorShape();
	const double far = deviations(shape, truth).norm();
	ASSERT_GT(far, 1.0);
	MapProjectOutInverseCompositional light(shape, level), heavy(shape, level, 1e8);
	ShapeVector a = truth, b = truth;
	light.fit(grey, a, 40, 0.01);
	heavy.fit(grey, b, 40, 0.01);
	EXPECT_LT(test::rmsPointError(a, truth), 0.25);
	EXPECT_LT(deviations(shape, b).norm(), 0.1 * far);
	EXPECT_GT(test::rmsPointError(b, truth), 4 * test::rmsPointError(a, truth));
	// The pose still fits: the face stays where it is.
	const Eigen::Vector2d ca = shapeCentroid(a), cb = shapeCentroid(b);
	EXPECT_LT((ca - cb).norm(), 1.0);
}

// Where the fit stops, the image's pull on each shape parameter and the
// prior's balance: the fitting error (|e_po|², n residual²) plus the prior,
// λ Σ b_i² / σ_i² with λ = weight × residualScale², is stationary along each
// mode the fit leaves 0.3 sd or more from the mean, at a weight heavy enough
// to hold the open mouth well short of the truth. On the synthetic model its
// slope there is 5-9% of the prior's alone; with λ three times too large or
// too small it is 60-240%.
TEST(MapProjectOutInverseCompositional, StopsWhereTheImageAndThePriorBalance)
{
	const FaceModel &m = test::syntheticModel();
	const FitLevel &level = m.fitLevels()[0];
	ASSERT_GT(level.residualScale, 0);
	test::FaceParams p = unseenFace();
	p.mouthOpen = 0.95;
	cv::Mat grey;
	toGreyFloat(test::renderFace(p), grey);
	const ShapeModel &shape = m.priorShape();
	const double weight = 2000;
	MapProjectOutInverseCompositional algo(shape, level, weight);
	const ShapeVector truth = test::faceLandmarks(p);
	ShapeVector fitted = truth;
	ASSERT_TRUE(algo.fit(grey, fitted, 200, 1e-5).converged);
	Eigen::VectorXd bs, truthBs;
	SimilarityTransform pose, truthPose;
	shape.project(fitted, bs, pose);
	shape.project(truth, truthBs, truthPose);
	const double lambda = weight * level.residualScale * level.residualScale;
	auto objective = [&](const Eigen::VectorXd &b) {
		const double r = algo.residual(grey, shape.instance(b, pose));
		double prior = 0;
		for (int i = 0; i < b.size(); ++i)
			prior += b[i] * b[i] / shape.variances()[i];
		return static_cast<double>(level.grey.mean().size()) * r * r + lambda * prior;
	};
	int checked = 0;
	for (int i = 0; i < shape.numParams(); ++i) {
		const double sd = std::sqrt(shape.variances()[i]);
		if (std::abs(bs[i]) < 0.3 * sd)
			continue;
		const double h = 0.02 * sd;
		Eigen::VectorXd up = bs, down = bs;
		up[i] += h;
		down[i] -= h;
		const double slope = (objective(up) - objective(down)) / (2 * h);
		const double priorSlope = 2 * lambda * bs[i] / shape.variances()[i];
		EXPECT_LT(std::abs(slope), 0.25 * std::abs(priorSlope)) << "mode " << i;
		// The prior held it towards the mean: the check is not of a prior
		// too light to matter.
		EXPECT_LT(std::abs(bs[i]), 0.9 * std::abs(truthBs[i])) << "mode " << i;
		++checked;
	}
	EXPECT_GE(checked, 1);
}

// The constant-Hessian solve: LDLT where H is well conditioned; where a
// direction's pivot is below 1e-9 of the largest, the minimum-norm solution,
// which leaves that direction alone instead of stepping 1e12 along it.
TEST(ProjectOutInverseCompositional, SolvesAConstantHessianAndLeavesItsDeadDirectionsAlone)
{
	struct Solver : ProjectOutInverseCompositional {
		using ProjectOutInverseCompositional::solveConstantHessian;
	};
	Eigen::MatrixXd rhs(2, 2);
	rhs << 1, 2, 1, -3;
	const Eigen::MatrixXd well = Eigen::Vector2d(4, 2).asDiagonal();
	const Eigen::MatrixXd x = Solver::solveConstantHessian(well, rhs);
	EXPECT_NEAR((well * x - rhs).norm(), 0, 1e-12);
	// The same, turned by 30 degrees, with one direction all but flat.
	const double c = std::cos(std::numbers::pi / 6), s = std::sin(std::numbers::pi / 6);
	Eigen::Matrix2d q;
	q << c, -s, s, c;
	const Eigen::MatrixXd flat = q * Eigen::Vector2d(1, 1e-12).asDiagonal() * q.transpose();
	const Eigen::MatrixXd y = Solver::solveConstantHessian(flat, rhs);
	ASSERT_TRUE(y.allFinite());
	// Along the live direction it solves; along the dead one it does not move.
	EXPECT_NEAR((q.col(0).transpose() * y - q.col(0).transpose() * rhs).norm(), 0, 1e-9);
	EXPECT_LT((q.col(1).transpose() * y).norm(), 1e-6);
}

TEST(AamFitter, NamesItsAlgorithms)
{
	EXPECT_EQ(*fittingAlgorithmKind("map-project-out"), FittingAlgorithmKind::MapProjectOut);
	EXPECT_EQ(*fittingAlgorithmKind("project-out"), FittingAlgorithmKind::ProjectOut);
	EXPECT_EQ(*fittingAlgorithmKind("robust-project-out"),
	          FittingAlgorithmKind::RobustProjectOut);
	EXPECT_EQ(*fittingAlgorithmKind("alternating"), FittingAlgorithmKind::Alternating);
	Result<FittingAlgorithmKind> bad = fittingAlgorithmKind("simultaneous");
	ASSERT_FALSE(bad);
	EXPECT_NE(bad.error().message().find("robust-project-out"), std::string::npos);
	const FaceModel &m = test::syntheticModel();
	AamFitter fitter(m, AamFitter::factoryFor(FittingAlgorithmKind::RobustProjectOut));
	EXPECT_STREQ(fitter.algorithm(0).name(), "robust project-out inverse compositional");
	AamFitter alternating(m, AamFitter::factoryFor(FittingAlgorithmKind::Alternating));
	EXPECT_STREQ(alternating.algorithm(0).name(), "alternating inverse compositional");
	// map-project-out fits with the model's prior shape model, at the weight given.
	AamFitter map(m, AamFitter::factoryFor(FittingAlgorithmKind::MapProjectOut, 20));
	const auto *mapLevel =
	        dynamic_cast<const MapProjectOutInverseCompositional *>(&map.algorithm(0));
	ASSERT_NE(mapLevel, nullptr);
	EXPECT_EQ(mapLevel->numParams(), 4 + m.priorShape().numParams());
	EXPECT_EQ(mapLevel->weight(), 20);
}

TEST(AamFitter, ConvergesOverThePyramid)
{
	const FaceModel &m = test::syntheticModel();
	AamFitter fitter(m);
	ASSERT_EQ(fitter.levels(), 2);
	EXPECT_STREQ(fitter.algorithm(0).name(), "project-out inverse compositional");
	const test::FaceParams p = unseenFace();
	fitter.setImage(test::renderFace(p));
	const ShapeVector truth = test::faceLandmarks(p);
	FitResult r;
	for (int sign : { 1, -1 }) {
		fitter.fit(perturbed(truth, sign), FitOptions{}, r);
		ASSERT_EQ(r.shape.size(), truth.size());
		EXPECT_TRUE(r.shape.allFinite());
		EXPECT_TRUE(r.converged) << sign;
		EXPECT_LT(test::rmsPointError(r.shape, truth), 0.25) << sign;
		EXPECT_NEAR(r.residual, fitter.residual(r.shape), 2e-3 * r.residual);
		EXPECT_LT(r.residual, fitter.residual(perturbed(truth, sign)));
	}
	// A grey frame fits the same as its colour original.
	cv::Mat grey;
	cv::cvtColor(test::renderFace(p), grey, cv::COLOR_BGR2GRAY);
	fitter.setImage(grey);
	FitResult g;
	fitter.fit(perturbed(truth), FitOptions{}, g);
	EXPECT_LT(test::rmsPointError(g.shape, truth), 0.25);
}

TEST(AamFitter, ConvergesFromFartherOnTheCoarseLevel)
{
	// The coarse level widens the basin: 10 pixels, 4 degrees and 8% off.
	const FaceModel &m = test::syntheticModel();
	AamFitter fitter(m);
	const test::FaceParams p = unseenFace();
	fitter.setImage(test::renderFace(p));
	const ShapeVector truth = test::faceLandmarks(p);
	FitResult r;
	const ShapeVector start = test::perturb(truth, 1.08, -4, -8, 6);
	ASSERT_GT(test::rmsPointError(start, truth), 10);
	fitter.fit(start, FitOptions{}, r);
	EXPECT_LT(test::rmsPointError(r.shape, truth), 0.25);
}

TEST(AamFitter, NeverWritesIntoTheCallersFrame)
{
	// A grey frame, then a colour frame of the same size: converting the second must
	// not land in the first (the caller's buffer, perhaps still queued elsewhere).
	const FaceModel &m = test::syntheticModel();
	AamFitter fitter(m);
	cv::Mat grey;
	cv::cvtColor(test::renderFace(unseenFace()), grey, cv::COLOR_BGR2GRAY);
	const cv::Mat original = grey.clone();
	fitter.setImage(grey);
	fitter.setImage(cv::Mat(grey.size(), CV_8UC3, cv::Scalar(10, 200, 30)));
	EXPECT_EQ(cv::norm(grey, original, cv::NORM_INF), 0);
	EXPECT_EQ(fitter.levelImage(0).type(), CV_32FC1);
	EXPECT_EQ(fitter.levelImage(1).size(), cv::Size(80, 80));
}

TEST(AamFitter, UsesTheAlgorithmFactoryPerLevel)
{
	const FaceModel &m = test::syntheticModel();
	int made = 0;
	AamFitter fitter(
	        m,
	        [&](const FaceModel &fm, const FitLevel &l) -> std::unique_ptr<FittingAlgorithm> {
		        ++made;
		        EXPECT_EQ(&fm, &m);
		        EXPECT_TRUE(&l == &m.fitLevels()[0] || &l == &m.fitLevels()[1]);
		        return std::make_unique<ProjectOutInverseCompositional>(fm.shape(), l);
	        });
	EXPECT_EQ(made, 2);
	const test::FaceParams p = unseenFace();
	fitter.setImage(test::renderFace(p));
	FitResult r;
	FitOptions o;
	o.coarsestLevel = 0; // the finest level only
	o.maxIterations = 1;
	fitter.fit(perturbed(test::faceLandmarks(p)), o, r);
	EXPECT_EQ(r.iterations, 1);
	EXPECT_FALSE(r.converged);
}

} // namespace
} // namespace th
