// Contact sheets: tiles in a grid with their landmarks drawn, and frames sampled
// over the committed fixture corpus with their captions.

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "capture/corpus_layout.h"
#include "temp_dir.h"
#include "tracking/contact_sheet.h"

namespace th {
namespace {

TEST(ContactSheetTest, LaysTilesOutInAGridWithTheirLandmarks)
{
	std::vector<SheetTile> tiles(3);
	for (SheetTile &t : tiles)
		t.image = cv::Mat(20, 30, CV_8UC3, cv::Scalar(0, 0, 0));
	tiles[1].xy = { 10, 10 };
	const cv::Mat sheet = composeContactSheet(tiles, 2);
	ASSERT_EQ(sheet.type(), CV_8UC3);
	// Two columns of 30 px, two rows of 20 px plus a caption strip each.
	EXPECT_EQ(sheet.cols, 60);
	EXPECT_GT(sheet.rows, 40);
	// The second tile's landmark is a green dot; the first tile has none.
	const cv::Vec3b dot = sheet.at<cv::Vec3b>(10, 30 + 10);
	EXPECT_GT(dot[1], 128);
	EXPECT_LT(dot[2], 64);
	EXPECT_EQ(sheet.at<cv::Vec3b>(10, 10), cv::Vec3b(0, 0, 0));
	EXPECT_TRUE(composeContactSheet({}, 2).empty());
}

TEST(ContactSheetTest, SamplesTheFixtureCorpus)
{
	Result<std::vector<SheetTile>> tiles =
	        sampleCorpusTiles(fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus", 4);
	ASSERT_TRUE(tiles) << tiles.error().message();
	ASSERT_EQ(tiles->size(), 4u);
	for (const SheetTile &t : *tiles) {
		EXPECT_FALSE(t.image.empty());
		EXPECT_EQ(t.xy.size(), 2u * 68);
		EXPECT_EQ(t.caption.find("s0"), 0u) << t.caption;
		EXPECT_EQ(t.caption.find("/?/"), std::string::npos) << t.caption;
	}
}

TEST(ContactSheetTest, SamplesEveryNthTrackedFrameWithItsConfidence)
{
	const fs::path corpus = fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus";
	Result<LandmarkTable> marks =
	        readLandmarksCsv(corpus / "takes" / "s0001" / corpus_file::kLandmarks);
	ASSERT_TRUE(marks) << marks.error().message();
	marks->confidence.assign(marks->rows(), 0.5);
	const size_t step = marks->rows() / 4;
	Result<std::vector<SheetTile>> tiles =
	        sampleTrackedTiles(takeUri(corpus, "s0001"), *marks, 4);
	ASSERT_TRUE(tiles) << tiles.error().message();
	ASSERT_EQ(tiles->size(), 4u);
	for (size_t i = 0; i < tiles->size(); ++i) {
		const SheetTile &t = (*tiles)[i];
		EXPECT_FALSE(t.image.empty());
		const size_t r = i * step;
		EXPECT_EQ(t.caption, "frame " + std::to_string(marks->frame[r]) + "  conf 0.50");
		ASSERT_EQ(t.xy.size(), 2u * 68);
		EXPECT_EQ(t.xy[7], marks->row(r)[7]);
	}
	Result<std::vector<SheetTile>> missing =
	        sampleTrackedTiles("file:/nonexistent/video.avi", *marks, 4);
	ASSERT_FALSE(missing);
	EXPECT_NE(missing.error().message().find("/nonexistent/video.avi"), std::string::npos)
	        << missing.error().message();
}

TEST(ContactSheetTest, WritesAPngThatReadsBack)
{
	test::TempDir tmp;
	const cv::Mat img(8, 12, CV_8UC3, cv::Scalar(1, 2, 3));
	ASSERT_TRUE(writePng(tmp / "a.png", img));
	const cv::Mat back = cv::imread((tmp / "a.png").string(), cv::IMREAD_COLOR);
	ASSERT_EQ(back.size(), img.size());
	EXPECT_EQ(back.at<cv::Vec3b>(4, 4), cv::Vec3b(1, 2, 3));
	EXPECT_FALSE(writePng(tmp / "empty.png", cv::Mat()));
}

} // namespace
} // namespace th
