// The tracker measured against ground truth, on the committed fixture: the
// error summary, a corpus with held-out takes, and a take scored as an
// annotated video.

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
	options.iod = { 0, 68 };
	const Result<VideoEvaluation> bad =
	        evaluateVideoTracking(takeUri(kCorpus, "s0001"), truth, options);
	ASSERT_FALSE(bad);
	EXPECT_NE(bad.error().message().find("point 68 of 68"), std::string::npos);
}

} // namespace
} // namespace th
