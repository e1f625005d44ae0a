// Annotated videos as the tracking evaluation and benchmark read them: the
// .pts ground truth named by frame number, and the training frames chosen
// among the annotated ones.

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "capture/corpus_layout.h"
#include "platform/landmarks_csv.h"
#include "platform/pts.h"
#include "temp_dir.h"
#include "tracking/annotated_frames.h"

namespace th {
namespace {

const fs::path kCorpus = fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus";

TEST(AnnotatedFramesTest, TrailingFrameNumbers)
{
	EXPECT_EQ(trailingFrameNumber("franck_00012"), 12);
	EXPECT_EQ(trailingFrameNumber("7"), 7);
	EXPECT_EQ(trailingFrameNumber("frame"), -1);
	EXPECT_EQ(trailingFrameNumber("f_1234567890123"), -1) << "13 digits";
	EXPECT_EQ(trailingFrameNumber("f_123456789012"), 123456789012);
}

TEST(AnnotatedFramesTest, ReadsThePtsFilesNamedByFrame)
{
	test::TempDir dir;
	ASSERT_TRUE(writePts(dir / "clip_0003.pts", std::vector<double>{ 2, 4, 6, 8 }));
	ASSERT_TRUE(writePts(dir / "clip_0010.pts", std::vector<double>{ 1, 1, 3, 3 }));
	ASSERT_TRUE(writePts(dir / "notes.pts", std::vector<double>{ 0, 0, 0, 0 }));
	Result<AnnotatedFrames> t = readAnnotatedFrames(dir.path(), 0.5);
	ASSERT_TRUE(t) << t.error().message();
	ASSERT_EQ(t->size(), 2u);
	EXPECT_EQ(t->at(3), (ShapeVector(4) << 1, 2, 3, 4).finished());
	ASSERT_TRUE(writePts(dir / "clip_0011.pts", std::vector<double>{ 1, 1, 3, 3, 5, 5 }));
	Result<AnnotatedFrames> mixed = readAnnotatedFrames(dir.path());
	ASSERT_FALSE(mixed);
	EXPECT_NE(mixed.error().message().find("clip_0011.pts: 3 points, the other files have 2"),
	          std::string::npos)
	        << mixed.error().message();
	ASSERT_TRUE(writePts(dir / "other_3.pts", std::vector<double>{ 2, 4, 6, 8 }));
	Result<AnnotatedFrames> twice = readAnnotatedFrames(dir.path());
	ASSERT_FALSE(twice);
	EXPECT_NE(twice.error().message().find("are both frame 3"), std::string::npos)
	        << twice.error().message();
	test::TempDir empty;
	EXPECT_FALSE(readAnnotatedFrames(empty.path()));
}

// The committed fixture take, with its exact landmarks of some frames as the
// annotation: the chosen frames are annotated ones, with their own landmarks.
TEST(AnnotatedFramesTest, ChoosesTrainingFramesAmongTheAnnotatedOnes)
{
	Result<LandmarkTable> marks = readLandmarksCsv(kCorpus / corpus_file::kTakesDir / "s0001" /
	                                               corpus_file::kLandmarks);
	ASSERT_TRUE(marks) << marks.error().message();
	AnnotatedFrames truth;
	for (size_t r = 0; r < 13; r += 3) // frames 0, 3, ... 12: reading stops at 12
		truth[marks->frame[r]] = Eigen::Map<const Eigen::VectorXd>(
		        marks->row(r), 2 * static_cast<Eigen::Index>(marks->numPoints));
	Result<AnnotatedTrainingSet> chosen =
	        chooseAnnotatedTrainingSet(takeUri(kCorpus, "s0001"), truth, 4);
	ASSERT_TRUE(chosen) << chosen.error().message();
	ASSERT_EQ(chosen->frames.size(), 4u);
	ASSERT_EQ(chosen->set.images.size(), 4u);
	for (size_t i = 0; i < 4; ++i) {
		const int64_t f = std::stoll(chosen->set.names[i]);
		EXPECT_TRUE(truth.count(f)) << f << " is not annotated";
		EXPECT_TRUE(chosen->frames.count(f));
		EXPECT_EQ(chosen->set.shapes[i], truth.at(f));
		EXPECT_FALSE(chosen->set.images[i].empty());
	}
	Result<AnnotatedTrainingSet> tooMany =
	        chooseAnnotatedTrainingSet(takeUri(kCorpus, "s0001"), truth, 6);
	ASSERT_FALSE(tooMany);
	EXPECT_NE(tooMany.error().message().find("5 annotated frames, fewer than the 6"),
	          std::string::npos);
}

} // namespace
} // namespace th
