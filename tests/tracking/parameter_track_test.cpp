// Parameter tracks: the CSV that `synth --params-out` writes read back, a take's
// track.params with its pose, and files made for another model refused.

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "synthetic_face.h"
#include "temp_dir.h"
#include "tracking/face_trajectory.h"
#include "tracking/parameter_track.h"

namespace th {
namespace {

TEST(ParameterTrackTest, CsvRoundTrip)
{
	const FaceModel &model = test::syntheticModel();
	const int ts = model.shape().numParams(), ta = model.appearance().numParams();
	Eigen::MatrixXd params(3, ts + ta);
	for (Eigen::Index r = 0; r < params.rows(); ++r)
		for (Eigen::Index c = 0; c < params.cols(); ++c)
			params(r, c) = 0.25 * static_cast<double>(r) - 0.5 * static_cast<double>(c);
	test::TempDir tmp;
	ASSERT_TRUE(writeFileAtomic(tmp / "p.csv", parameterCsv({ 0, 0.04, 0.08 }, params, ts)));
	Result<ParameterTrack> t = readParameterTrack(tmp / "p.csv", model);
	ASSERT_TRUE(t) << t.error().message();
	ASSERT_EQ(t->frames(), 3u);
	EXPECT_NEAR(t->fps, 25, 1e-6);
	EXPECT_TRUE(t->pose.empty());
	EXPECT_NEAR(t->bs(2, 0), params(2, 0), 1e-6);
	EXPECT_NEAR(t->ba(1, ta - 1), params(1, ts + ta - 1), 1e-6);
}

TEST(ParameterTrackTest, NamesTheFileAndLineOfABadCsv)
{
	test::TempDir tmp;
	ASSERT_TRUE(writeFileAtomic(tmp / "bad.csv", "frame,time,bs0\n0,0,1\n"));
	Result<ParameterTrack> t = readParameterTrack(tmp / "bad.csv", test::syntheticModel());
	ASSERT_FALSE(t);
	EXPECT_NE(t.error().message().find((tmp / "bad.csv").string() + ":1"), std::string::npos)
	        << t.error().message();
}

TEST(ParameterTrackTest, ReadsATrackedTakeWithItsPose)
{
	const FaceModel &model = test::syntheticModel();
	const int ts = model.shape().numParams(), ta = model.appearance().numParams();
	FaceTrajectory traj;
	traj.modelFingerprint = model.fingerprint();
	traj.fps = 25;
	traj.resize(2, ts, ta);
	for (size_t i = 0; i < 2; ++i) {
		FaceEncoding e;
		e.bs = Eigen::VectorXd::Constant(ts, 0.1 * static_cast<double>(i));
		e.ba = Eigen::VectorXd::Zero(ta);
		e.pose = SimilarityTransform::fromScaleAngle(1.5, 0, 0, 0);
		traj.set(i, static_cast<int64_t>(i), 1.0f, e);
	}
	test::TempDir tmp;
	ASSERT_TRUE(writeFaceTrajectory(tmp / "track.params", traj));
	Result<ParameterTrack> t = readParameterTrack(tmp / "track.params", model);
	ASSERT_TRUE(t) << t.error().message();
	ASSERT_EQ(t->frames(), 2u);
	ASSERT_EQ(t->pose.size(), 2u);
	EXPECT_NEAR(t->bs(1, 0), 0.1, 1e-6);

	traj.modelFingerprint ^= 1;
	ASSERT_TRUE(writeFaceTrajectory(tmp / "other.params", traj));
	EXPECT_FALSE(readParameterTrack(tmp / "other.params", model));
}

} // namespace
} // namespace th
