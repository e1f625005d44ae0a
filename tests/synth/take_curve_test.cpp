// A take's face-space curve: the frames of track.params on the audio clock,
// lost fits left out, and the faults named.

#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "synth/take_curve.h"
#include "synthesis_fixture.h"
#include "synthetic_face.h"
#include "temp_dir.h"
#include "tracking/face_trajectory.h"

namespace th {
namespace {

class TakeCurveTest : public ::testing::Test
{
protected:
	void SetUp() override
	{
		const FaceModel &model = test::syntheticModel();
		talker_ = test::SyntheticTalker::forModel(model);
		labels_ = test::labels("sil m aa p iy sil");
		ASSERT_TRUE(test::writeCorpus(tmp_ / "corpus", model, talker_, { labels_ }));
		Result<Corpus> c = Corpus::open(tmp_ / "corpus");
		ASSERT_TRUE(c) << c.error().message();
		corpus_.emplace(std::move(*c));
		id_ = corpus_->info().takes.front();
	}

	fs::path params() const { return corpus_->takeDir(id_) / "track.params"; }

	test::TempDir tmp_;
	test::SyntheticTalker talker_;
	std::vector<Label> labels_;
	std::optional<Corpus> corpus_;
	std::string id_;
};

TEST_F(TakeCurveTest, FollowsTheTrackedFramesInTime)
{
	Result<TakeCurve> c =
	        loadTakeCurve(*corpus_, test::syntheticModel(), id_, "track.params", 0.3);
	ASSERT_TRUE(c) << c.error().message();
	const FaceTrajectory t = *readFaceTrajectory(params());
	EXPECT_EQ(c->dropped, 0);
	EXPECT_EQ(static_cast<size_t>(c->values.rows()), t.frames());
	EXPECT_EQ(c->pose.rows(), c->values.rows());
	EXPECT_NEAR(c->start, 0, 1e-9);
	EXPECT_NEAR(c->end, static_cast<double>(t.frames() - 1) / test::kTestFps, 1e-6);
	// Mid-phone the curve is the talker's value.
	std::vector<double> row(static_cast<size_t>(c->values.cols()));
	const double at = 0.3; // the middle of "m"
	c->curve.evaluate(at, row);
	const Eigen::VectorXd want = talker_.value(labels_, at);
	for (size_t k = 0; k < row.size(); ++k)
		EXPECT_NEAR(row[k], want[static_cast<Eigen::Index>(k)], 1e-6) << k;
}

TEST_F(TakeCurveTest, LeavesOutFramesBelowTheConfidence)
{
	FaceTrajectory t = *readFaceTrajectory(params());
	t.confidence[3] = 0.1f;
	t.confidence[4] = 0.29f;
	ASSERT_TRUE(writeFaceTrajectory(params(), t));
	Result<TakeCurve> c =
	        loadTakeCurve(*corpus_, test::syntheticModel(), id_, "track.params", 0.3);
	ASSERT_TRUE(c) << c.error().message();
	EXPECT_EQ(c->dropped, 2);
	EXPECT_EQ(static_cast<size_t>(c->values.rows()), t.frames() - 2);
	Result<TakeCurve> all =
	        loadTakeCurve(*corpus_, test::syntheticModel(), id_, "track.params", 0);
	ASSERT_TRUE(all) << all.error().message();
	EXPECT_EQ(all->dropped, 0);
	// Nothing confident enough: an empty curve, every frame dropped.
	Result<TakeCurve> none =
	        loadTakeCurve(*corpus_, test::syntheticModel(), id_, "track.params", 2.0);
	ASSERT_TRUE(none) << none.error().message();
	EXPECT_EQ(none->values.rows(), 0);
	EXPECT_EQ(static_cast<size_t>(none->dropped), t.frames());
}

TEST_F(TakeCurveTest, RefusesAnotherModelsTrajectory)
{
	FaceTrajectory t = *readFaceTrajectory(params());
	t.modelFingerprint ^= 1;
	ASSERT_TRUE(writeFaceTrajectory(params(), t));
	EXPECT_FALSE(loadTakeCurve(*corpus_, test::syntheticModel(), id_, "track.params", 0));
	EXPECT_FALSE(loadTakeCurve(*corpus_, test::syntheticModel(), id_, "missing.params", 0));
}

} // namespace
} // namespace th
