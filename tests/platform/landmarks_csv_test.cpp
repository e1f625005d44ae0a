#include <cmath>

#include <gtest/gtest.h>

#include "platform/landmarks_csv.h"
#include "temp_dir.h"

namespace th {
namespace {

LandmarkTable sampleTable(bool withConfidence)
{
	LandmarkTable t;
	t.numPoints = 3;
	for (int r = 0; r < 4; r++) {
		t.frame.push_back(r * 2);
		for (int p = 0; p < 3; p++) {
			t.xy.push_back(10.0 * p + r + 0.123456);
			t.xy.push_back(-5.5 + p * 0.25 - r);
		}
		if (withConfidence)
			t.confidence.push_back(0.25 * r);
	}
	return t;
}

TEST(LandmarksCsv, RoundTripWithinFourDecimals)
{
	test::TempDir dir;
	for (bool conf : { false, true }) {
		const LandmarkTable t = sampleTable(conf);
		ASSERT_TRUE(writeLandmarksCsv(dir / "l.csv", t));
		Result<LandmarkTable> back = readLandmarksCsv(dir / "l.csv");
		ASSERT_TRUE(back) << back.error().message();
		EXPECT_EQ(back->numPoints, 3);
		EXPECT_EQ(back->frame, t.frame);
		ASSERT_EQ(back->xy.size(), t.xy.size());
		for (size_t i = 0; i < t.xy.size(); i++)
			EXPECT_NEAR(back->xy[i], t.xy[i], 5e-5);
		EXPECT_EQ(back->confidence.size(), t.confidence.size());
		EXPECT_DOUBLE_EQ(back->row(2)[1], -5.5 - 2);
	}
}

TEST(LandmarksCsv, FixedFormattingIsByteIdentical)
{
	test::TempDir dir;
	const LandmarkTable t = sampleTable(true);
	ASSERT_TRUE(writeLandmarksCsv(dir / "a.csv", t));
	const std::string text = test::readText(dir / "a.csv");
	EXPECT_EQ(text.substr(0, text.find('\n')), "frame,x0,y0,x1,y1,x2,y2,confidence");
	EXPECT_NE(text.find("\n0,0.1235,-5.5000,10.1235,-5.2500,20.1235,-5.0000,0.0000\n"),
	          std::string::npos)
	        << text;
	// Reading and writing again gives the same bytes.
	Result<LandmarkTable> back = readLandmarksCsv(dir / "a.csv");
	ASSERT_TRUE(back);
	ASSERT_TRUE(writeLandmarksCsv(dir / "b.csv", *back));
	EXPECT_EQ(test::readText(dir / "b.csv"), text);
}

TEST(LandmarksCsv, HeaderOnlyIsAnEmptyTable)
{
	test::TempDir dir;
	test::writeText(dir / "e.csv", "frame,x0,y0,x1,y1\n");
	auto r = readLandmarksCsv(dir / "e.csv");
	ASSERT_TRUE(r) << r.error().message();
	EXPECT_EQ(r->numPoints, 2);
	EXPECT_EQ(r->rows(), 0u);
}

void expectCorrupt(const std::string &text, const std::string &needle)
{
	test::TempDir dir;
	test::writeText(dir / "bad.csv", text);
	auto r = readLandmarksCsv(dir / "bad.csv");
	ASSERT_FALSE(r) << "accepted: " << text;
	EXPECT_EQ(r.error().code(), ErrorCode::Corrupt);
	EXPECT_NE(r.error().message().find("bad.csv"), std::string::npos);
	EXPECT_NE(r.error().message().find(needle), std::string::npos) << r.error().message();
}

TEST(LandmarksCsv, RejectsMalformed)
{
	expectCorrupt("", "no header");
	expectCorrupt("0,1,2\n", "header");
	expectCorrupt("frame,x0,y0,x1\n", "header");
	expectCorrupt("frame,y0,x0\n0,1,2\n", "header");
	expectCorrupt("frame,x0,y0\n0,1\n", "columns");         // a dropped value
	expectCorrupt("frame,x0,y0\n0,1,2,3\n", "columns");     // one too many
	expectCorrupt("frame,x0,y0\n0,1,abc\n", "column 3");    // not a number
	expectCorrupt("frame,x0,y0\n0,1,nan\n", "finite");      // NaN
	expectCorrupt("frame,x0,y0\n1,1,2\n1,1,2\n", "follow"); // repeated frame
	expectCorrupt("frame,x0,y0\n-1,1,2\n", "non-negative");
	expectCorrupt("frame,x0,y0\n0,1,2\n\n1,1,2\n", "blank"); // hole in the table
	expectCorrupt("frame,x0,y0,confidence\n0,1,2,x\n", "confidence");
	expectCorrupt("frame,x0,y0\n0,1e308,2\n", "a million pixels"); // finite, but no image's
	expectCorrupt("frame,x0,y0\n0,1,-1000001\n", "a million pixels");
	// The line number of the fault is given.
	expectCorrupt("frame,x0,y0\n0,1,2\n1,1,2\n2,1\n", ":4:");
}

TEST(LandmarksCsv, ToleratesCrlfAndTrailingBlankLines)
{
	test::TempDir dir;
	test::writeText(dir / "ok.csv", "frame,x0,y0\r\n0,1.5,2\r\n3,4,5\r\n\r\n");
	auto r = readLandmarksCsv(dir / "ok.csv");
	ASSERT_TRUE(r) << r.error().message();
	EXPECT_EQ(r->rows(), 2u);
	EXPECT_EQ(r->frame[1], 3);
}

TEST(LandmarksCsv, WriterValidates)
{
	test::TempDir dir;
	LandmarkTable t = sampleTable(false);
	t.xy.pop_back();
	EXPECT_FALSE(writeLandmarksCsv(dir / "w.csv", t));
	t = sampleTable(false);
	t.confidence = { 1.0 };
	EXPECT_FALSE(writeLandmarksCsv(dir / "w.csv", t));
	t = sampleTable(false);
	t.frame[2] = t.frame[1];
	EXPECT_FALSE(writeLandmarksCsv(dir / "w.csv", t));
	t = sampleTable(false);
	t.xy[3] = std::nan("");
	EXPECT_FALSE(writeLandmarksCsv(dir / "w.csv", t));
	t = sampleTable(false);
	t.numPoints = 0;
	EXPECT_FALSE(writeLandmarksCsv(dir / "w.csv", t));
	EXPECT_FALSE(std::filesystem::exists(dir / "w.csv"));
}

TEST(LandmarksCsv, MissingFileIsNotFound)
{
	test::TempDir dir;
	auto r = readLandmarksCsv(dir / "none.csv");
	ASSERT_FALSE(r);
	EXPECT_EQ(r.error().code(), ErrorCode::NotFound);
}

} // namespace
} // namespace th
