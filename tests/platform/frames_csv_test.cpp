#include <gtest/gtest.h>

#include "platform/frames_csv.h"
#include "temp_dir.h"

namespace th {
namespace {

TEST(FramesCsv, RoundTrip)
{
	test::TempDir dir;
	const std::vector<int64_t> ts = { 1'000'000'000'123, 1'000'040'000'000, 1'000'040'000'000,
		                          1'000'120'000'001 };
	ASSERT_TRUE(writeFramesCsv(dir / "frames.csv", ts));
	EXPECT_EQ(test::readText(dir / "frames.csv"),
	          "frame,timestamp_ns\n0,1000000000123\n1,1000040000000\n2,1000040000000\n"
	          "3,1000120000001\n");
	auto back = readFramesCsv(dir / "frames.csv");
	ASSERT_TRUE(back) << back.error().message();
	EXPECT_EQ(*back, ts);
}

TEST(FramesCsv, EmptyTake)
{
	test::TempDir dir;
	ASSERT_TRUE(writeFramesCsv(dir / "frames.csv", {}));
	auto back = readFramesCsv(dir / "frames.csv");
	ASSERT_TRUE(back);
	EXPECT_TRUE(back->empty());
}

TEST(FramesCsv, WriterRefusesBackwardsTime)
{
	test::TempDir dir;
	const std::vector<int64_t> ts = { 10, 5 };
	EXPECT_FALSE(writeFramesCsv(dir / "frames.csv", ts));
	EXPECT_FALSE(std::filesystem::exists(dir / "frames.csv"));
}

void expectCorrupt(const std::string &text, const std::string &needle)
{
	test::TempDir dir;
	test::writeText(dir / "frames.csv", text);
	auto r = readFramesCsv(dir / "frames.csv");
	ASSERT_FALSE(r) << "accepted: " << text;
	EXPECT_EQ(r.error().code(), ErrorCode::Corrupt);
	EXPECT_NE(r.error().message().find("frames.csv"), std::string::npos);
	EXPECT_NE(r.error().message().find(needle), std::string::npos) << r.error().message();
}

TEST(FramesCsv, RejectsMalformed)
{
	expectCorrupt("", "header");
	expectCorrupt("frame,time\n0,1\n", "header");
	expectCorrupt("frame,timestamp_ns\n0,10\n2,30\n", "frame 1 was expected"); // dropped row
	expectCorrupt("frame,timestamp_ns\n1,10\n", "frame 0 was expected");
	expectCorrupt("frame,timestamp_ns\n0,10\n1,5\n", "before the previous");
	expectCorrupt("frame,timestamp_ns\n0,10.5\n", "integers");
	expectCorrupt("frame,timestamp_ns\n0,10,3\n", "integers");
	expectCorrupt("frame,timestamp_ns\n0,10\n\n1,20\n", "blank");
}

} // namespace
} // namespace th
