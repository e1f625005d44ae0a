// Training sets: image folders paired with .pts files, corpus frames with their
// landmarks, the frame list syntax and the choice of frames that cover the shapes.

#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "platform/pts.h"
#include "synthetic_face.h"
#include "temp_dir.h"
#include "tracking/training_set.h"

namespace th {
namespace {

const fs::path kFixtureCorpus = fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus";

TEST(TrainingSetTest, PairsImagesWithLandmarksByStem)
{
	test::TempDir tmp;
	fs::create_directories(tmp / "img");
	fs::create_directories(tmp / "pts");
	const test::FaceSet faces = test::trainingFaces(3);
	for (int i = 0; i < 3; ++i) {
		const std::string stem = "f" + std::to_string(i);
		ASSERT_TRUE(cv::imwrite((tmp / "img" / (stem + ".png")).string(), faces.images[i]));
		std::vector<double> xy(faces.shapes[i].data(),
		                       faces.shapes[i].data() + faces.shapes[i].size());
		ASSERT_TRUE(writePts(tmp / "pts" / (stem + ".pts"), xy));
	}
	Result<TrainingSet> set = loadImageFolder(tmp / "img", tmp / "pts", 2.0);
	ASSERT_TRUE(set) << set.error().message();
	ASSERT_EQ(set->images.size(), 3u);
	ASSERT_EQ(set->shapes.size(), 3u);
	EXPECT_EQ(set->names[0], "f0");
	EXPECT_NEAR(set->shapes[1][0], 2.0 * faces.shapes[1][0], 1e-9);
}

TEST(TrainingSetTest, AddsALabellingFoldersLabelledFrames)
{
	test::TempDir tmp;
	fs::create_directories(tmp / "lab");
	const test::FaceSet faces = test::trainingFaces(4);
	TrainingSet set;
	set.images = { faces.images[0], faces.images[1] };
	set.shapes = { faces.shapes[0], faces.shapes[1] };
	set.names = { "a", "b" };
	// Two labelled frames, one frame without a label, and the contact sheet.
	for (int i = 2; i < 4; ++i) {
		const std::string stem = "frame_00000" + std::to_string(i);
		ASSERT_TRUE(cv::imwrite((tmp / "lab" / (stem + ".png")).string(), faces.images[i]));
		std::vector<double> xy(faces.shapes[i].data(),
		                       faces.shapes[i].data() + faces.shapes[i].size());
		ASSERT_TRUE(writePts(tmp / "lab" / (stem + ".pts"), xy));
	}
	ASSERT_TRUE(cv::imwrite((tmp / "lab" / "frame_000009.png").string(), faces.images[0]));
	ASSERT_TRUE(cv::imwrite((tmp / "lab" / "contact_sheet.png").string(), faces.images[0]));
	ASSERT_TRUE(addLabellingFolder(set, tmp / "lab"));
	ASSERT_EQ(set.images.size(), 4u);
	ASSERT_EQ(set.shapes.size(), 4u);
	EXPECT_EQ(set.names[2], (tmp / "lab" / "frame_000002").string());
	EXPECT_EQ(set.shapes[3], faces.shapes[3]);
	// Labels of another point count are refused; an empty folder too.
	ASSERT_TRUE(writePts(tmp / "lab" / "frame_000002.pts", std::vector<double>{ 1, 2, 3, 4 }));
	EXPECT_FALSE(addLabellingFolder(set, tmp / "lab"));
	fs::create_directories(tmp / "empty");
	EXPECT_FALSE(addLabellingFolder(set, tmp / "empty"));
	EXPECT_EQ(set.images.size(), 4u);
}

TEST(TrainingSetTest, RefusesAFolderWithoutPairs)
{
	test::TempDir tmp;
	fs::create_directories(tmp / "img");
	fs::create_directories(tmp / "pts");
	ASSERT_TRUE(cv::imwrite((tmp / "img" / "lonely.png").string(),
	                        test::trainingFaces(1).images[0]));
	Result<TrainingSet> set = loadImageFolder(tmp / "img", tmp / "pts");
	ASSERT_FALSE(set);
	EXPECT_NE(set.error().message().find((tmp / "img").string()), std::string::npos)
	        << set.error().message();
}

TEST(TrainingSetTest, ParsesFrameLists)
{
	Result<std::vector<TakeFrame>> list = parseFrameList("s0001:10,s0002:40");
	ASSERT_TRUE(list) << list.error().message();
	ASSERT_EQ(list->size(), 2u);
	EXPECT_EQ((*list)[0], TakeFrame("s0001", 10));
	EXPECT_EQ((*list)[1], TakeFrame("s0002", 40));
	Result<std::vector<TakeFrame>> lines = parseFrameList("s0003 5\ns0004 6");
	ASSERT_TRUE(lines) << lines.error().message();
	EXPECT_EQ((*lines)[1], TakeFrame("s0004", 6));
	EXPECT_FALSE(parseFrameList("s0001:ten"));
	EXPECT_FALSE(parseFrameList("s0001"));
}

TEST(TrainingSetTest, LoadsCorpusFramesWithTheirLandmarks)
{
	Result<TrainingSet> set =
	        loadCorpusFrames(kFixtureCorpus, { { "s0001", 3 }, { "s0002", 7 } });
	ASSERT_TRUE(set) << set.error().message();
	ASSERT_EQ(set->images.size(), 2u);
	EXPECT_FALSE(set->images[0].empty());
	EXPECT_EQ(set->shapes[0].size(), 2 * 68);
	EXPECT_FALSE(loadCorpusFrames(kFixtureCorpus, { { "s0001", 1'000'000 } }));
}

TEST(TrainingSetTest, PicksDistinctFramesAcrossTheTakes)
{
	Result<std::vector<TakeFrame>> picked =
	        pickCorpusFrames(kFixtureCorpus, { "s0001", "s0002" }, 6);
	ASSERT_TRUE(picked) << picked.error().message();
	ASSERT_EQ(picked->size(), 6u);
	const std::set<TakeFrame> distinct(picked->begin(), picked->end());
	EXPECT_EQ(distinct.size(), 6u);
	for (const TakeFrame &f : *picked)
		EXPECT_TRUE(f.first == "s0001" || f.first == "s0002");
}

} // namespace
} // namespace th
