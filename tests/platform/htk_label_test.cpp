#include <gtest/gtest.h>

#include "platform/htk_label.h"
#include "temp_dir.h"

namespace th {
namespace {

TEST(HtkLabel, RoundTrip)
{
	test::TempDir dir;
	const std::vector<Label> labels = {
		{ 0, 2'300'000, "sil" },
		{ 2'300'000, 3'100'000, "hh" },
		{ 3'100'000, 4'000'000, "ah" },
		{ 4'500'000, 9'000'000, "sil" }, // gaps are allowed by the format
	};
	ASSERT_TRUE(writeHtkLabels(dir / "a.lab", labels));
	EXPECT_EQ(test::readText(dir / "a.lab"),
	          "0 2300000 sil\n2300000 3100000 hh\n3100000 4000000 ah\n4500000 9000000 sil\n");
	Result<std::vector<Label>> back = readHtkLabels(dir / "a.lab");
	ASSERT_TRUE(back) << back.error().message();
	ASSERT_EQ(back->size(), labels.size());
	for (size_t i = 0; i < labels.size(); i++) {
		EXPECT_EQ((*back)[i].start, labels[i].start);
		EXPECT_EQ((*back)[i].end, labels[i].end);
		EXPECT_EQ((*back)[i].name, labels[i].name);
	}
	EXPECT_DOUBLE_EQ((*back)[1].startSeconds(), 0.23);
	EXPECT_DOUBLE_EQ((*back)[3].endSeconds(), 0.9);
}

TEST(HtkLabel, AcceptsScoresBlankLinesAndCrlf)
{
	auto r = parseHtkLabels("0 100 sil -12.5\r\n\r\n100 200 aa\n", "x.lab");
	ASSERT_TRUE(r) << r.error().message();
	ASSERT_EQ(r->size(), 2u);
	EXPECT_EQ((*r)[0].name, "sil");
	EXPECT_EQ((*r)[1].end, 200);
}

TEST(HtkLabel, EmptyTextIsNoLabels)
{
	auto r = parseHtkLabels("", "x.lab");
	ASSERT_TRUE(r);
	EXPECT_TRUE(r->empty());
}

void expectCorrupt(const std::string &text, const std::string &needle)
{
	auto r = parseHtkLabels(text, "take/phones.lab");
	ASSERT_FALSE(r) << "accepted: " << text;
	EXPECT_EQ(r.error().code(), ErrorCode::Corrupt);
	EXPECT_NE(r.error().message().find("take/phones.lab:"), std::string::npos)
	        << r.error().message();
	EXPECT_NE(r.error().message().find(needle), std::string::npos) << r.error().message();
}

TEST(HtkLabel, RejectsMalformed)
{
	expectCorrupt("0 100\n", "fields");
	expectCorrupt("0 100 aa 1 2\n", "fields");
	expectCorrupt("0 x aa\n", "integers");
	expectCorrupt("0 1.5 aa\n", "integers");
	expectCorrupt("0 100 aa notascore\n", "score");
	expectCorrupt("-5 100 aa\n", "negative");
	expectCorrupt("100 100 aa\n", "not after");
	expectCorrupt("0 100 aa\n50 200 bb\n", "before the previous");
	expectCorrupt("#!MLF!#\n", "MLF");
	expectCorrupt("0 100 aa\n///\n0 100 bb\n", "///");
	// Times a reader would size frames or samples by: past a day is corrupt.
	expectCorrupt("0 9223372036854775807 sil\n", "more than 24 hours");
	expectCorrupt("0 100 sil\n100 864000000001 aa\n", "more than 24 hours");
	expectCorrupt("0 99999999999999999999 sil\n", "integers");
	EXPECT_TRUE(parseHtkLabels("0 864000000000 sil\n", "day.lab")); // exactly 24 hours
	// The line number is in the message.
	auto r = parseHtkLabels("0 100 aa\n\n100 50 bb\n", "f.lab");
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("f.lab:3:"), std::string::npos) << r.error().message();
}

TEST(HtkLabel, WriterRefusesWhatTheReaderWouldReject)
{
	test::TempDir dir;
	EXPECT_FALSE(writeHtkLabels(dir / "a.lab", { { 10, 10, "aa" } }));
	EXPECT_FALSE(writeHtkLabels(dir / "a.lab", { { 0, 10, "aa" }, { 5, 20, "bb" } }));
	EXPECT_FALSE(writeHtkLabels(dir / "a.lab", { { 0, 10, "a a" } }));
	EXPECT_FALSE(writeHtkLabels(dir / "a.lab", { { 0, 10, "" } }));
	EXPECT_FALSE(std::filesystem::exists(dir / "a.lab"));
}

TEST(HtkLabel, MissingFileIsNotFound)
{
	test::TempDir dir;
	auto r = readHtkLabels(dir / "none.lab");
	ASSERT_FALSE(r);
	EXPECT_EQ(r.error().code(), ErrorCode::NotFound);
	EXPECT_NE(r.error().message().find("none.lab"), std::string::npos);
}

} // namespace
} // namespace th
