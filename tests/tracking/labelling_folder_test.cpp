// The labelling folder's rule: a rerun of `label` replaces or
// removes only its own untouched proposals, keeps every corrected .pts with its
// frame, refuses a folder of another video's frames, and changes nothing when
// it fails part-way.

#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "limited_child.h"
#include "platform/pts.h"
#include "temp_dir.h"
#include "tracking/labelling_folder.h"
#include "write_faults.h"

namespace th {
namespace {

// Frame i of a made-up video, and the proposal a deterministic predictor makes for it.
cv::Mat frameImage(int i)
{
	return cv::Mat(12, 16, CV_8UC3, cv::Scalar(10 * i, 200 - 10 * i, 7));
}
std::vector<double> proposalFor(int i)
{
	return { 1.5 + i, 2.0, 3.25, 4.0 + i };
}

// One run of `label` over frames 0..frames-1 of the video (`video` offsets
// every image, standing for another video), choosing `chosen`.
Result<std::unique_ptr<LabellingFolder>> runLabel(const fs::path &dir,
                                                  const std::vector<int> &chosen, int frames = 10,
                                                  int video = 0, bool proposals = true)
{
	Result<std::unique_ptr<LabellingFolder>> folder = LabellingFolder::open(dir);
	if (!folder)
		return folder.error();
	for (int i = 0; i < frames; ++i) {
		const bool isChosen = std::find(chosen.begin(), chosen.end(), i) != chosen.end();
		if (!isChosen && !(*folder)->hasEarlier(i))
			continue;
		const std::vector<double> p = proposalFor(i);
		Result<std::vector<double>> label = (*folder)->addFrame(
		        i, frameImage(i + video), isChosen, proposals,
		        proposals ? std::span<const double>(p) : std::span<const double>());
		if (!label)
			return label.error();
	}
	if (Status s = (*folder)->commit(frameImage(0)); !s)
		return s.error();
	return folder;
}

bool present(const fs::path &p)
{
	std::error_code ec;
	return fs::exists(p, ec);
}

TEST(LabellingFolderTest, WritesTheChosenFramesTheirProposalsAndTheSheet)
{
	test::TempDir dir;
	Result<std::unique_ptr<LabellingFolder>> f = runLabel(dir / "lab", { 2, 5 });
	ASSERT_TRUE(f) << f.error().message();
	EXPECT_TRUE(present(dir / "lab" / "frame_000002.png"));
	EXPECT_TRUE(present(dir / "lab" / "contact_sheet.png"));
	Result<std::vector<double>> pts = readPts(dir / "lab" / "frame_000005.pts");
	ASSERT_TRUE(pts) << pts.error().message();
	EXPECT_EQ(*pts, proposalFor(5));
	EXPECT_FALSE(present(dir / "lab" / "frame_000003.png"));
	EXPECT_TRUE((*f)->kept().empty());
	EXPECT_EQ(labelFrameStem(42), "frame_000042");
}

TEST(LabellingFolderTest, ARerunRemovesUntouchedProposalsAndKeepsCorrectedOnes)
{
	test::TempDir dir;
	const fs::path lab = dir / "lab";
	ASSERT_TRUE(runLabel(lab, { 1, 2, 3, 4 }));
	// Frame 2 is corrected by hand, frame 4's file is half edited (unreadable),
	// and the user keeps notes in the folder.
	const std::vector<double> mine = { 9, 9, 8, 8 };
	ASSERT_TRUE(writePts(lab / "frame_000002.pts", mine));
	ASSERT_TRUE(writeFileAtomic(lab / "frame_000004.pts", "version: 1\nn_points: 2\n{\n1 2\n"));
	ASSERT_TRUE(writeFileAtomic(lab / "notes.txt", "mine"));

	// The rerun chooses 3 and 4 only.
	Result<std::unique_ptr<LabellingFolder>> f = runLabel(lab, { 3, 4 });
	ASSERT_TRUE(f) << f.error().message();
	EXPECT_FALSE(present(lab / "frame_000001.png")) << "an untouched proposal not chosen stays";
	EXPECT_FALSE(present(lab / "frame_000001.pts"));
	EXPECT_EQ((*f)->removed(), 2);
	EXPECT_TRUE(present(lab / "frame_000002.png")) << "a corrected label lost its frame";
	EXPECT_EQ(*readPts(lab / "frame_000002.pts"), mine);
	EXPECT_FALSE(readPts(lab / "frame_000004.pts")) << "a chosen frame's edit was replaced";
	EXPECT_EQ(*readPts(lab / "frame_000003.pts"), proposalFor(3));
	EXPECT_EQ(test::snapshotFolder(lab).at("notes.txt"), "mine");
	EXPECT_EQ((*f)->kept(),
	          (std::vector<std::string>{ "frame_000002.pts", "frame_000004.pts" }));
}

TEST(LabellingFolderTest, WithoutProposalsNoEarlierLabelIsReplaced)
{
	test::TempDir dir;
	const fs::path lab = dir / "lab";
	ASSERT_TRUE(runLabel(lab, { 1, 2 }));
	Result<std::unique_ptr<LabellingFolder>> f = runLabel(lab, { 2 }, 10, 0, false);
	ASSERT_TRUE(f) << f.error().message();
	EXPECT_EQ(*readPts(lab / "frame_000001.pts"), proposalFor(1));
	EXPECT_EQ(*readPts(lab / "frame_000002.pts"), proposalFor(2));
	EXPECT_EQ((*f)->kept().size(), 2u);
}

TEST(LabellingFolderTest, AnotherVideosFolderIsRefusedAndLeftAsItWas)
{
	test::TempDir dir;
	const fs::path lab = dir / "lab";
	ASSERT_TRUE(runLabel(lab, { 1, 5 }));
	const auto before = test::snapshotFolder(dir.path());
	Result<std::unique_ptr<LabellingFolder>> f = runLabel(lab, { 3, 5 }, 10, 1);
	ASSERT_FALSE(f);
	EXPECT_NE(f.error().message().find("frame_000001.png: is not frame 1"), std::string::npos)
	        << f.error().message();
	EXPECT_EQ(test::snapshotFolder(dir.path()), before);
}

TEST(LabellingFolderTest, EarlierFramesPastTheVideosEndAreLeftAndListed)
{
	test::TempDir dir;
	const fs::path lab = dir / "lab";
	ASSERT_TRUE(runLabel(lab, { 1, 8 }));
	Result<std::unique_ptr<LabellingFolder>> f = runLabel(lab, { 1 }, 5);
	ASSERT_TRUE(f) << f.error().message();
	EXPECT_TRUE(present(lab / "frame_000008.pts"));
	EXPECT_EQ((*f)->unvisited(), std::vector<std::string>{ "frame_000008.pts" });
}

TEST(LabellingFolderTest, AFrameNameThatIsNotAFileIsRefused)
{
	test::TempDir dir;
	fs::create_directories(dir / "lab" / "frame_000001.pts");
	Result<std::unique_ptr<LabellingFolder>> f = LabellingFolder::open(dir / "lab");
	ASSERT_FALSE(f);
	EXPECT_NE(f.error().message().find("frame_000001.pts: is not a regular file"),
	          std::string::npos);
}

// A write failing part-way (the file-size limit: at the first frame, and at
// the contact sheet, the last and largest file) leaves the earlier run's
// folder exactly as it was: no new proposal, no removal, no temporary.
TEST(LabellingFolderTest, AWriteFaultChangesNothing)
{
	test::TempDir dir;
	const fs::path lab = dir / "lab";
	ASSERT_TRUE(runLabel(lab, { 1, 2 }));
	ASSERT_TRUE(writePts(lab / "frame_000002.pts", std::vector<double>{ 9, 9, 8, 8 }));
	const auto before = test::snapshotFolder(dir.path());
	cv::Mat sheet(64, 64, CV_8UC3);
	cv::randu(sheet, cv::Scalar::all(0), cv::Scalar::all(255));
	const auto rerun = [&] {
		Result<std::unique_ptr<LabellingFolder>> f = LabellingFolder::open(lab);
		if (!f)
			return Status(f.error());
		for (int i = 1; i <= 4; ++i) {
			const std::vector<double> p = proposalFor(i);
			if (Result<std::vector<double>> l =
			            (*f)->addFrame(i, frameImage(i), i >= 3, true, p);
			    !l)
				return Status(l.error());
		}
		return (*f)->commit(sheet);
	};
	for (uint64_t limit : { uint64_t{ 0 }, uint64_t{ 4096 } }) {
		SCOPED_TRACE("writes limited to " + std::to_string(limit) + " bytes");
		const test::ChildOutcome out = test::runLimited(test::fileSizeLimit(limit), rerun);
		EXPECT_TRUE(out.failedCleanly()) << out.describe();
		EXPECT_NE(out.message.find(lab.string()), std::string::npos) << out.message;
		EXPECT_EQ(test::snapshotFolder(dir.path()), before);
	}
	const test::ChildOutcome out = test::runLimited(test::fileSizeLimit(1 << 20), rerun);
	ASSERT_TRUE(out.ok()) << out.describe();
	EXPECT_FALSE(present(lab / "frame_000001.png"));
	EXPECT_TRUE(present(lab / "frame_000004.pts"));
	EXPECT_EQ(*readPts(lab / "frame_000002.pts"), (std::vector<double>{ 9, 9, 8, 8 }));
}

} // namespace
} // namespace th
