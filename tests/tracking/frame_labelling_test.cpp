// The label pipeline on a committed fixture take: the frames chosen, written
// with a contact sheet, and a rerun that keeps what the user wrote.

#include <string>

#include <gtest/gtest.h>

#include "capture/corpus_layout.h"
#include "platform/landmarks_csv.h"
#include "platform/pts.h"
#include "temp_dir.h"
#include "tracking/frame_labelling.h"

namespace th {
namespace {

const fs::path kCorpus = fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus";

int countFiles(const fs::path &dir, const std::string &ext)
{
	int n = 0;
	for (const fs::directory_entry &e : fs::directory_iterator(dir))
		n += e.path().extension() == ext;
	return n;
}

TEST(FrameLabellingTest, ChoosesWritesAndKeepsTheUsersLabels)
{
	test::TempDir dir;
	LabellingOptions options;
	options.count = 4;
	options.proposals = false; // dlib's 100 MB predictor is for the end-to-end test
	Result<LabellingReport> r = labelVideo(takeUri(kCorpus, "s0001"), dir / "lab", options);
	ASSERT_TRUE(r) << r.error().message();
	EXPECT_EQ(r->frames, 42);
	EXPECT_EQ(r->chosen, 4);
	EXPECT_EQ(r->proposed, 0);
	EXPECT_EQ(countFiles(dir / "lab", ".png"), 5) << "4 frames and the contact sheet";
	EXPECT_TRUE(fs::exists(r->contactSheet));

	// The user labels one of the frames; a rerun choosing fewer keeps it.
	std::string first;
	for (const fs::directory_entry &e : fs::directory_iterator(dir / "lab"))
		if (e.path().filename().string().starts_with("frame_") && first.empty())
			first = e.path().stem().string();
	ASSERT_FALSE(first.empty());
	ASSERT_TRUE(writePts(dir / "lab" / (first + ".pts"), std::vector<double>{ 1, 2, 3, 4 }));
	options.count = 3;
	r = labelVideo(takeUri(kCorpus, "s0001"), dir / "lab", options);
	ASSERT_TRUE(r) << r.error().message();
	EXPECT_EQ(r->kept, std::vector<std::string>{ first + ".pts" });
	EXPECT_TRUE(fs::exists(dir / "lab" / (first + ".png")));
	EXPECT_FALSE(labelVideo(takeUri(kCorpus, "nothere"), dir / "lab", options));
}

TEST(FrameLabellingTest, WeakestFramesAreTheLeastConfidentSpreadApart)
{
	LandmarkTable track;
	track.numPoints = 1;
	track.frame = { 0, 1, 2, 3, 4, 5, 6, 7, 8, 9 };
	track.xy.assign(20, 0.0);
	track.confidence = { 0.9, 0.2, 0.1, 0.3, 0.9, 0.9, 0.5, 0.4, 0.9, 0.15 };
	// Frame 2, then 9 (0.15); 1 and 3 are within 3 frames of 2, 7 of 9; then 6.
	Result<std::vector<int64_t>> w = weakestFrames(track, 3, 3);
	ASSERT_TRUE(w) << w.error().message();
	EXPECT_EQ(*w, (std::vector<int64_t>{ 2, 9, 6 }));
	// Spacing 1: simply the least confident.
	EXPECT_EQ(*weakestFrames(track, 4, 1), (std::vector<int64_t>{ 2, 9, 1, 3 }));
	track.confidence.clear();
	EXPECT_FALSE(weakestFrames(track, 3, 3));
}

TEST(FrameLabellingTest, FromATrackItLabelsTheFramesTheModelExplainsWorst)
{
	test::TempDir dir;
	// A track of s0001 (42 frames) whose confidence dips at frames 30 and 10.
	LandmarkTable track;
	track.numPoints = 1;
	for (int64_t f = 0; f < 42; ++f) {
		track.frame.push_back(f);
		track.xy.insert(track.xy.end(), { 1.0, 2.0 });
		track.confidence.push_back(f == 30 ? 0.1 : f == 10 ? 0.2 : 0.9);
	}
	ASSERT_TRUE(writeLandmarksCsv(dir / "track.csv", track));
	LabellingOptions options;
	options.count = 2;
	options.proposals = false;
	options.fromTrack = dir / "track.csv";
	Result<LabellingReport> r = labelVideo(takeUri(kCorpus, "s0001"), dir / "lab", options);
	ASSERT_TRUE(r) << r.error().message();
	EXPECT_EQ(r->chosen, 2);
	EXPECT_TRUE(fs::exists(dir / "lab" / "frame_000030.png"));
	EXPECT_TRUE(fs::exists(dir / "lab" / "frame_000010.png"));
	// A track naming frames the video does not have is refused, and nothing is written.
	track.frame.back() = 500;
	track.confidence.back() = 0.0;
	ASSERT_TRUE(writeLandmarksCsv(dir / "other.csv", track));
	options.fromTrack = dir / "other.csv";
	Result<LabellingReport> bad = labelVideo(takeUri(kCorpus, "s0001"), dir / "lab2", options);
	ASSERT_FALSE(bad);
	EXPECT_NE(bad.error().message().find("another video"), std::string::npos)
	        << bad.error().message();
	EXPECT_FALSE(fs::exists(dir / "lab2" / "frame_000030.png"));
}

} // namespace
} // namespace th
