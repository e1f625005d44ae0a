// Corpus tracking: every take of a small corpus of the procedural face tracked
// into track.csv and track.params, with the stats adding up over the takes.

#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "capture/corpus.h"
#include "synthetic_face.h"
#include "temp_dir.h"
#include "tracking/corpus_tracking.h"
#include "tracking/face_trajectory.h"

namespace th {
namespace {

// A take of `frames` frames of the procedural face, its mouth opening and closing.
void writeFaceTake(Corpus &corpus, const std::string &id, int frames)
{
	TakeInfo info;
	info.id = id;
	info.transcript = "a face";
	info.source = "test";
	Result<std::unique_ptr<TakeWriter>> w = TakeWriter::begin(corpus, info);
	ASSERT_TRUE(w) << w.error().message();
	for (int i = 0; i < frames; ++i) {
		test::FaceParams p;
		p.mouthOpen = 0.2 + 0.6 * (i % 4) / 3.0;
		ASSERT_TRUE((*w)->writeFrame(test::renderFace(p), i * 40'000'000LL));
	}
	ASSERT_TRUE((*w)->commit());
}

Corpus faceCorpus(const fs::path &dir, const std::vector<std::pair<std::string, int>> &takes)
{
	CorpusInfo ci;
	ci.width = test::kImageSize;
	ci.height = test::kImageSize;
	ci.fps = 25;
	Result<Corpus> corpus = Corpus::create(dir, ci);
	EXPECT_TRUE(corpus) << corpus.error().message();
	for (const auto &[id, n] : takes)
		writeFaceTake(*corpus, id, n);
	return std::move(*corpus);
}

TEST(CorpusTrackingTest, TracksEveryTakeIntoItsFolder)
{
	test::TempDir tmp;
	const Corpus corpus = faceCorpus(tmp.path(), { { "a", 5 }, { "b", 3 } });
	std::vector<std::string> seen;
	Result<TrackStats> stats =
	        trackCorpus(test::syntheticModel(), tmp.path(), 2,
	                    [&](int done, int all, const std::string &id) {
		                    EXPECT_EQ(all, 2);
		                    EXPECT_EQ(done, static_cast<int>(seen.size()) + 1);
		                    seen.push_back(id);
	                    });
	ASSERT_TRUE(stats) << stats.error().message();
	EXPECT_EQ(stats->frames, 8);
	EXPECT_EQ(seen.size(), 2u);
	for (const auto &[id, n] :
	     std::vector<std::pair<std::string, int>>{ { "a", 5 }, { "b", 3 } }) {
		Result<LandmarkTable> marks = readLandmarksCsv(corpus.takeDir(id) / "track.csv");
		ASSERT_TRUE(marks) << marks.error().message();
		EXPECT_EQ(marks->frame.size(), static_cast<size_t>(n));
		EXPECT_EQ(marks->numPoints, test::kFacePoints);
		Result<FaceTrajectory> traj =
		        readFaceTrajectory(corpus.takeDir(id) / "track.params");
		ASSERT_TRUE(traj) << traj.error().message();
		EXPECT_EQ(traj->frames(), static_cast<size_t>(n));
		EXPECT_EQ(traj->modelFingerprint, test::syntheticModel().fingerprint());
		EXPECT_DOUBLE_EQ(traj->fps, 25);
	}
}

TEST(CorpusTrackingTest, TrackSourceFindsTheFace)
{
	test::TempDir tmp;
	const Corpus corpus = faceCorpus(tmp.path(), { { "a", 4 } });
	LandmarkTable marks;
	FaceTrajectory traj;
	Result<TrackStats> stats = trackSource(test::syntheticModel(),
	                                       "take:" + tmp.path().string() + "/a", marks, &traj);
	ASSERT_TRUE(stats) << stats.error().message();
	EXPECT_EQ(stats->frames, 4);
	ASSERT_EQ(marks.confidence.size(), 4u);
	// The face is drawn where the model's mean pose puts it, so each fit lands on it.
	for (int i = 0; i < 4; ++i) {
		test::FaceParams p;
		p.mouthOpen = 0.2 + 0.6 * (i % 4) / 3.0;
		const ShapeVector truth = test::faceLandmarks(p);
		ShapeVector got(2 * test::kFacePoints);
		for (int k = 0; k < 2 * test::kFacePoints; ++k)
			got[k] = marks.xy[static_cast<size_t>(i * 2 * test::kFacePoints + k)];
		EXPECT_LT(test::rmsPointError(got, truth), 2.0) << "frame " << i;
	}
}

TEST(CorpusTrackingTest, NamesTheTakeThatFails)
{
	test::TempDir tmp;
	faceCorpus(tmp.path(), { { "good", 2 }, { "broken", 2 } });
	fs::remove(tmp.path() / "takes" / "broken" / "video.avi");
	Result<TrackStats> stats = trackCorpus(test::syntheticModel(), tmp.path(), 1, {});
	ASSERT_FALSE(stats);
	EXPECT_NE(stats.error().message().find("broken"), std::string::npos)
	        << stats.error().message();
	EXPECT_EQ(stats.error().message().find("good"), std::string::npos)
	        << stats.error().message();
}

} // namespace
} // namespace th
