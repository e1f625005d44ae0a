#include <gtest/gtest.h>

#include "huge_claims.h"
#include "synthetic_face.h"
#include "temp_dir.h"
#include "tracking/corpus_tracking.h"
#include "tracking/face_trajectory.h"
#include "write_faults.h"

namespace th {
namespace {

FaceTrajectory sampleTrajectory(const FaceModel &m)
{
	FaceTrajectory t;
	t.modelFingerprint = m.fingerprint();
	t.fps = 29.97;
	const int ts = m.shape().numParams(), ta = m.appearance().numParams();
	t.resize(5, ts, ta);
	for (size_t r = 0; r < 5; ++r) {
		FaceEncoding e;
		const double k = static_cast<double>(r);
		e.pose = { 0.01 * k, -0.02 * k, 80 + k, 79.5 - k };
		e.bs = Eigen::VectorXd::LinSpaced(ts, -k, k / 3);
		e.ba = Eigen::VectorXd::LinSpaced(ta, 1 + k, 2 * k - 7.25);
		t.set(r, static_cast<int64_t>(3 + 2 * r), 0.5f + 0.1f * static_cast<float>(r), e);
	}
	return t;
}

TEST(FaceTrajectory, SetAndEncodingAgree)
{
	const FaceModel &m = test::syntheticModel();
	const FaceTrajectory t = sampleTrajectory(m);
	ASSERT_EQ(t.frames(), 5u);
	const FaceEncoding e = t.encoding(2);
	EXPECT_EQ(e.pose.tx, 82);
	EXPECT_EQ(e.pose.b, -0.04);
	EXPECT_EQ(e.bs, Eigen::VectorXd::LinSpaced(m.shape().numParams(), -2, 2.0 / 3));
	EXPECT_EQ(t.frame[2], 7);
	EXPECT_FLOAT_EQ(t.confidence[2], 0.7f);
}

TEST(FaceTrajectory, WriteReadRoundTrip)
{
	const FaceModel &m = test::syntheticModel();
	const FaceTrajectory t = sampleTrajectory(m);
	test::TempDir dir;
	ASSERT_TRUE(writeFaceTrajectory(dir / "track.params", t));
	Result<FaceTrajectory> back = readFaceTrajectory(dir / "track.params");
	ASSERT_TRUE(back) << back.error().message();
	EXPECT_EQ(back->modelFingerprint, t.modelFingerprint);
	EXPECT_EQ(back->fps, t.fps);
	EXPECT_EQ(back->frame, t.frame);
	EXPECT_EQ(back->confidence, t.confidence);
	EXPECT_EQ(back->pose, t.pose);
	EXPECT_EQ(back->bs, t.bs);
	EXPECT_EQ(back->ba, t.ba);
	EXPECT_TRUE(checkTrajectoryModel(*back, m, dir / "track.params"));

	// An empty take round-trips too.
	FaceTrajectory empty;
	empty.modelFingerprint = 7;
	empty.resize(0, 3, 2);
	ASSERT_TRUE(writeFaceTrajectory(dir / "empty.params", empty));
	Result<FaceTrajectory> e = readFaceTrajectory(dir / "empty.params");
	ASSERT_TRUE(e) << e.error().message();
	EXPECT_EQ(e->frames(), 0u);
	EXPECT_EQ(e->bs.cols(), 3);
	EXPECT_EQ(e->ba.cols(), 2);
}

TEST(FaceTrajectory, CheckRefusesAnotherModel)
{
	const FaceModel &m = test::syntheticModel();
	FaceTrajectory t = sampleTrajectory(m);
	t.modelFingerprint ^= 0x100u;
	const Status s = checkTrajectoryModel(t, m, "take7/track.params");
	ASSERT_FALSE(s);
	EXPECT_NE(s.error().message().find("take7/track.params"), std::string::npos);
	EXPECT_NE(s.error().message().find("another face model"), std::string::npos);
	// The right fingerprint but the wrong number of parameters is refused too.
	FaceTrajectory narrow = sampleTrajectory(m);
	narrow.bs.conservativeResize(Eigen::NoChange, narrow.bs.cols() - 1);
	EXPECT_FALSE(checkTrajectoryModel(narrow, m, "x"));
}

TEST(FaceTrajectory, RefusesOtherFiles)
{
	const FaceModel &m = test::syntheticModel();
	test::TempDir dir;
	ASSERT_TRUE(m.save(dir / "face.model"));
	Result<FaceTrajectory> r = readFaceTrajectory(dir / "face.model");
	ASSERT_FALSE(r);
	EXPECT_EQ(r.error().code(), ErrorCode::Corrupt);
	EXPECT_NE(r.error().message().find((dir / "face.model").string()), std::string::npos);
	ASSERT_TRUE(writeFaceTrajectory(dir / "t.params", sampleTrajectory(m)));
	std::string bytes = test::readText(dir / "t.params");
	bytes[bytes.size() - 10] ^= 1;
	test::writeText(dir / "t.params", bytes);
	r = readFaceTrajectory(dir / "t.params");
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("checksum"), std::string::npos);
	EXPECT_EQ(readFaceTrajectory(dir / "none.params").error().code(), ErrorCode::NotFound);
}

TEST(FaceTrajectory, WriteSurvivesWriteFaults)
{
	const FaceTrajectory t = sampleTrajectory(test::syntheticModel());
	test::TempDir dir;
	test::checkWriteFaults(dir / "track.params",
	                       [&](const fs::path &p) { return writeFaceTrajectory(p, t); });
}

TEST(FaceTrajectory, AFileClaimingGigabytesIsRefusedBeforeAllocating)
{
	test::TempDir dir;
	const fs::path file = dir / "track.params";
	ASSERT_TRUE(writeFaceTrajectory(file, sampleTrajectory(test::syntheticModel())));
	test::expectArrayClaimRefused(file, [](const fs::path &p) {
		auto loaded = readFaceTrajectory(p);
		return loaded ? Status() : Status(loaded.error());
	});
}

TEST(FaceTrajectory, CorpusCheckReadsATakesTrajectory)
{
	test::TempDir dir;
	const FaceTrajectory t = sampleTrajectory(test::syntheticModel()); // frames 3, 5, .. 11
	TakeInfo take;
	take.id = "t1";
	take.frameCount = 12;
	std::vector<CheckFault> faults;
	checkTakeTrajectory(dir.path(), take, faults); // none: nothing to check
	EXPECT_TRUE(faults.empty());

	const fs::path file = dir / "track.params";
	ASSERT_TRUE(writeFaceTrajectory(file, t));
	checkTakeTrajectory(dir.path(), take, faults);
	EXPECT_TRUE(faults.empty()) << faults[0].fault;

	take.frameCount = 10;
	checkTakeTrajectory(dir.path(), take, faults);
	ASSERT_EQ(faults.size(), 1u);
	EXPECT_EQ(faults[0].file, file);
	EXPECT_NE(faults[0].fault.find("row 4 is frame 11"), std::string::npos) << faults[0].fault;

	faults.clear();
	const std::string bytes = test::readText(file);
	test::writeText(file, bytes.substr(0, bytes.size() - 9));
	checkTakeTrajectory(dir.path(), take, faults);
	ASSERT_EQ(faults.size(), 1u);
	EXPECT_NE(faults[0].fault.find("checksum"), std::string::npos) << faults[0].fault;

	faults.clear();
	test::writeText(file, std::string(300, '\x5a'));
	checkTakeTrajectory(dir.path(), take, faults);
	ASSERT_EQ(faults.size(), 1u);
	EXPECT_NE(faults[0].fault.find("not a"), std::string::npos) << faults[0].fault;
}

} // namespace
} // namespace th
