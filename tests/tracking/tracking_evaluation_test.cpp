// The tracker measured against ground truth, on the committed fixture: the
// error summary, a corpus with held-out takes, and a take scored as an
// annotated video.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "capture/corpus_layout.h"
#include "platform/landmarks_csv.h"
#include "tracking/tracking_evaluation.h"

namespace th {
namespace {

const fs::path kCorpus = fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus";

TEST(TrackingEvaluationTest, ErrorSummary)
{
	ErrorStats e;
	EXPECT_EQ(e.mean(), 0);
	EXPECT_EQ(e.quantile(0.5), 0);
	EXPECT_EQ(e.max(), 0);
	e.errors = { 4, 1, 3, 2, 10 };
	EXPECT_DOUBLE_EQ(e.mean(), 4);
	EXPECT_DOUBLE_EQ(e.quantile(0.5), 3);
	EXPECT_DOUBLE_EQ(e.quantile(0.0), 1);
	EXPECT_DOUBLE_EQ(e.quantile(1.0), 10);
	EXPECT_DOUBLE_EQ(e.max(), 10);
	EXPECT_DOUBLE_EQ(e.shareAbove(3), 0.4);
	const double a[] = { 0, 0, 10, 10 }, b[] = { 3, 4, 10, 10 };
	EXPECT_DOUBLE_EQ(meanPointError(a, b, 2), 2.5);
}

TEST(TrackingEvaluationTest, HeldOutTakesOfACorpus)
{
	CorpusEvaluationOptions options;
	options.trainCount = 8;
	options.holdout = 1;
	Result<CorpusEvaluation> e = evaluateCorpusTracking(kCorpus, options);
	ASSERT_TRUE(e) << e.error().message();
	ASSERT_EQ(e->perTake.size(), 1u);
	EXPECT_TRUE(e->perTake.count("s0012"));
	EXPECT_EQ(e->trainingFrames.size(), 8u);
	for (const std::string &name : e->trainingFrames)
		EXPECT_EQ(name.find("s0012"), std::string::npos) << "trained on a held-out take";
	EXPECT_EQ(static_cast<int64_t>(e->errors.errors.size()), e->stats.frames);
	// The synthetic talker, tracked by a model of its own frames: well under a pixel.
	EXPECT_LT(e->errors.mean(), 1.0);
	options.holdout = 12;
	EXPECT_FALSE(evaluateCorpusTracking(kCorpus, options));
}

// The tracking issue's synthetic protocol on the committed fixture: train on
// frames n/4 and 3n/4 of takes 1-10, none of which shows a blink; score takes
// 11 and 12, which each blink (frames 15-17).
CorpusEvaluationOptions blinkProtocol()
{
	CorpusEvaluationOptions options;
	options.trainTakes = { 1, 10 };
	options.trainAt = { 0.25, 0.75 };
	options.scoreTakes = { 11, 12 };
	return options;
}

TEST(TrackingEvaluationTest, TrainsOnFramesAtFractionsOfTakesAndScoresOthers)
{
	Result<CorpusEvaluation> e = evaluateCorpusTracking(kCorpus, blinkProtocol());
	ASSERT_TRUE(e) << e.error().message();
	ASSERT_EQ(e->trainingFrames.size(), 20u);
	// s0001 has 42 frames: frames 10 and 31.
	EXPECT_NE(std::find(e->trainingFrames.begin(), e->trainingFrames.end(), "s0001:10"),
	          e->trainingFrames.end());
	EXPECT_NE(std::find(e->trainingFrames.begin(), e->trainingFrames.end(), "s0001:31"),
	          e->trainingFrames.end());
	ASSERT_EQ(e->perTake.size(), 2u);
	EXPECT_TRUE(e->perTake.count("s0011") && e->perTake.count("s0012"));
	EXPECT_EQ(e->reach.errors.size(), e->errors.errors.size());
	EXPECT_GE(e->worstPoint.error, e->errors.max());
	EXPECT_TRUE(e->worstPoint.take == "s0011" || e->worstPoint.take == "s0012");
}

TEST(TrackingEvaluationTest, TheEyeClosureModeTracksABlinkNoTrainingFrameShowed)
{
	// On the shape model's modes (no prior shape model of more modes, whose
	// smallest ones may close the lids a little themselves).
	CorpusEvaluationOptions options = blinkProtocol();
	options.model.priorShape.reset();
	options.model.eyeClosureMode = false;
	Result<CorpusEvaluation> open = evaluateCorpusTracking(kCorpus, options);
	ASSERT_TRUE(open) << open.error().message();
	// Without it the lids stay open through the blinks: the model cannot
	// close them (its reach is as far off), and an eyelid is pixels off.
	const std::set<int> lids{ 37, 38, 40, 41, 43, 44, 46, 47 };
	EXPECT_GT(open->worstPoint.error, 3.0);
	EXPECT_TRUE(lids.count(open->worstPoint.point)) << open->worstPoint.point;
	EXPECT_GT(open->reachWorstPoint.error, 3.0);

	options.model.eyeClosureMode = true;
	Result<CorpusEvaluation> closing = evaluateCorpusTracking(kCorpus, options);
	ASSERT_TRUE(closing) << closing.error().message();
	EXPECT_EQ(closing->model.shape().numParams(), open->model.shape().numParams() + 1);
	EXPECT_LT(closing->reachWorstPoint.error, 2.0);
	EXPECT_LT(closing->worstPoint.error, 2.0)
	        << closing->worstPoint.take << " frame " << closing->worstPoint.frame << " point "
	        << closing->worstPoint.point;
	EXPECT_LT(closing->errors.mean(), open->errors.mean());

	// The default, the prior shape model with the mode too, holds the blinks.
	Result<CorpusEvaluation> prior = evaluateCorpusTracking(kCorpus, blinkProtocol());
	ASSERT_TRUE(prior) << prior.error().message();
	ASSERT_TRUE(prior->model.hasPriorShape());
	EXPECT_LT(prior->worstPoint.error, 2.0)
	        << prior->worstPoint.take << " frame " << prior->worstPoint.frame << " point "
	        << prior->worstPoint.point;
}

TEST(TrackingEvaluationTest, RefusesSplitsThatDoNotHold)
{
	CorpusEvaluationOptions options = blinkProtocol();
	options.scoreTakes = { 10, 12 }; // take 10 is trained on too
	EXPECT_FALSE(evaluateCorpusTracking(kCorpus, options));
	options.scoreTakes = { 11, 13 }; // the corpus has 12
	EXPECT_FALSE(evaluateCorpusTracking(kCorpus, options));
	options.scoreTakes = { 0, 0 };
	options.trainTakes = { 1, 12 }; // leaves the default held-out takes trained on
	EXPECT_FALSE(evaluateCorpusTracking(kCorpus, options));
	options = blinkProtocol();
	options.trainAt = { 0.5, 1.0 }; // frame n does not exist
	EXPECT_FALSE(evaluateCorpusTracking(kCorpus, options));
}

TEST(TrackingEvaluationTest, ATakeAsAnAnnotatedVideo)
{
	Result<LandmarkTable> marks = readLandmarksCsv(kCorpus / corpus_file::kTakesDir / "s0001" /
	                                               corpus_file::kLandmarks);
	ASSERT_TRUE(marks) << marks.error().message();
	AnnotatedFrames truth;
	for (size_t r = 0; r < marks->rows(); r += 2)
		truth[marks->frame[r]] = Eigen::Map<const Eigen::VectorXd>(
		        marks->row(r), 2 * static_cast<Eigen::Index>(marks->numPoints));
	VideoEvaluationOptions options;
	options.trainCount = 8;
	Result<VideoEvaluation> e =
	        evaluateVideoTracking(takeUri(kCorpus, "s0001"), truth, options);
	ASSERT_TRUE(e) << e.error().message();
	EXPECT_EQ(e->training.size(), 8u);
	// Every annotated frame not trained on is scored, in inter-ocular distances.
	EXPECT_EQ(e->errors.errors.size(), truth.size() - 8);
	EXPECT_LT(e->errors.mean(), 0.05);
	// The shape model's reach is measured on the same frames. The fixture's
	// shapes come from a few parameters the model was trained on, so it
	// reaches them closely, and the tracker cannot do much better than it.
	ASSERT_EQ(e->reach.errors.size(), e->errors.errors.size());
	std::printf("tracked %.4f IOD, the shape model's reach %.4f\n", e->errors.mean(),
	            e->reach.mean());
	EXPECT_LT(e->reach.mean(), 0.01);
	EXPECT_LT(e->reach.mean(), e->errors.mean() + 0.002);
	options.iod = { 0, 68 };
	const Result<VideoEvaluation> bad =
	        evaluateVideoTracking(takeUri(kCorpus, "s0001"), truth, options);
	ASSERT_FALSE(bad);
	EXPECT_NE(bad.error().message().find("point 68 of 68"), std::string::npos);
}

TEST(TrackingEvaluationTest, TrainsOnFixedFramesAndScoresARangeLikeTheProtocol)
{
	Result<LandmarkTable> marks = readLandmarksCsv(kCorpus / corpus_file::kTakesDir / "s0001" /
	                                               corpus_file::kLandmarks);
	ASSERT_TRUE(marks) << marks.error().message();
	AnnotatedFrames truth;
	for (size_t r = 0; r < marks->rows(); ++r)
		truth[marks->frame[r]] = Eigen::Map<const Eigen::VectorXd>(
		        marks->row(r), 2 * static_cast<Eigen::Index>(marks->numPoints));
	const int64_t last = truth.rbegin()->first, half = last / 2;
	VideoEvaluationOptions options;
	options.trainFrames = evenlySpacedFrames(0, half, 8);
	options.scoreFrom = half + 1;
	options.scoreTo = last;
	Result<VideoEvaluation> e =
	        evaluateVideoTracking(takeUri(kCorpus, "s0001"), truth, options);
	ASSERT_TRUE(e) << e.error().message();
	EXPECT_EQ(e->training, options.trainFrames);
	// Only the second half is scored, every frame of it, with its confidence.
	ASSERT_EQ(e->scoredFrames.size(), static_cast<size_t>(last - half));
	EXPECT_EQ(e->scoredFrames.front(), half + 1);
	EXPECT_EQ(e->scoredFrames.back(), last);
	EXPECT_EQ(e->confidence.size(), e->scoredFrames.size());
	EXPECT_EQ(e->calibration.accepted + e->calibration.rejected, e->scoredFrames.size());
	EXPECT_LT(e->errors.mean(), 0.05);
	// No point's mean offset is longer than its mean error, and so for the
	// reach.
	EXPECT_GT(e->offset.mean, 0);
	EXPECT_LE(e->offset.mean, e->errors.mean() + 1e-12);
	EXPECT_LE(e->reachOffset.mean, e->reach.mean() + 1e-12);
	// A frame to train on that is not annotated is refused, naming it.
	options.trainFrames.insert(last + 100);
	Result<VideoEvaluation> bad =
	        evaluateVideoTracking(takeUri(kCorpus, "s0001"), truth, options);
	ASSERT_FALSE(bad);
	EXPECT_NE(bad.error().message().find(std::to_string(last + 100)), std::string::npos)
	        << bad.error().message();
	// And a range with nothing to score.
	options.trainFrames = evenlySpacedFrames(0, half, 8);
	options.scoreFrom = last + 1;
	options.scoreTo = last + 10;
	EXPECT_FALSE(evaluateVideoTracking(takeUri(kCorpus, "s0001"), truth, options));
}

TEST(TrackingEvaluationTest, EvenlySpacedFramesAreTheProtocolsFrames)
{
	const std::set<int64_t> f = evenlySpacedFrames(0, 499, 30);
	ASSERT_EQ(f.size(), 30u);
	int k = 0;
	for (int64_t x : f)
		EXPECT_EQ(x, std::llround(k++ * 499.0 / 29.0));
	EXPECT_EQ(evenlySpacedFrames(10, 20, 1), (std::set<int64_t>{ 10 }));
	EXPECT_TRUE(evenlySpacedFrames(10, 20, 0).empty());
}

TEST(TrackingEvaluationTest, ConfidenceCalibration)
{
	// Confidence falling as the error grows: r = -1 on ranks.
	const std::vector<double> errors = { 0.01, 0.02, 0.03, 0.10, 0.20 };
	const std::vector<double> confidence = { 0.9, 0.8, 0.7, 0.2, 0.1 };
	const ConfidenceCalibration c = calibrateConfidence(errors, confidence, 0.3);
	EXPECT_DOUBLE_EQ(c.threshold, 0.3);
	EXPECT_LT(c.pearson, -0.9);
	EXPECT_DOUBLE_EQ(c.spearman, -1.0);
	EXPECT_EQ(c.accepted, 3u);
	EXPECT_EQ(c.rejected, 2u);
	EXPECT_DOUBLE_EQ(c.acceptedMean, 0.02);
	EXPECT_DOUBLE_EQ(c.acceptedMax, 0.03);
	EXPECT_DOUBLE_EQ(c.rejectedMean, 0.15);
	// Nothing rejected, and too few frames for a correlation.
	const ConfidenceCalibration few = calibrateConfidence({ 0.1, 0.2 }, { 0.9, 0.8 }, 0.3);
	EXPECT_TRUE(std::isnan(few.pearson));
	EXPECT_TRUE(std::isnan(few.rejectedMean));
	EXPECT_EQ(few.accepted, 2u);
}

TEST(TrackingEvaluationTest, ConstantOffsetPerPoint)
{
	// Two points over three frames: the first always (3, 4) off, the second
	// off by (±1, 0) in turn, so that only the first has a constant offset.
	const std::vector<ShapeVector> offsets = {
		(ShapeVector(4) << 3, 4, 1, 0).finished(),
		(ShapeVector(4) << 3, 4, -1, 0).finished(),
		(ShapeVector(4) << 3, 4, 1, 0).finished(),
	};
	const ConstantOffset c = constantOffset(offsets);
	// Point 1's mean offset is (1/3, 0).
	EXPECT_NEAR(c.mean, (5.0 + 1.0 / 3.0) / 2, 1e-12);
	// Left: point 0 nothing, point 1 |±1 - 1/3| = 2/3, 4/3, 2/3.
	EXPECT_NEAR(c.errorWithout, (2.0 / 3.0 + 4.0 / 3.0 + 2.0 / 3.0) / 3 / 2, 1e-12);
	EXPECT_EQ(constantOffset({}).mean, 0);
}

} // namespace
} // namespace th
