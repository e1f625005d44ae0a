#include <clocale>

#include <gtest/gtest.h>

#include "platform/text_fields.h"

namespace th {
namespace {

TEST(TextFields, ParsesWholeFieldsOnly)
{
	int64_t i = 0;
	EXPECT_TRUE(parseInt64(" 42 ", i));
	EXPECT_EQ(i, 42);
	EXPECT_TRUE(parseInt64("-9223372036854775808", i));
	EXPECT_FALSE(parseInt64("9223372036854775808", i)); // overflow
	EXPECT_FALSE(parseInt64("12a", i));
	EXPECT_FALSE(parseInt64("", i));
	EXPECT_FALSE(parseInt64("+1", i));
	double d = 0;
	EXPECT_TRUE(parseDouble("-1.25e2", d));
	EXPECT_EQ(d, -125.0);
	EXPECT_FALSE(parseDouble("1,5", d));
	EXPECT_FALSE(parseDouble("inf", d));
	EXPECT_FALSE(parseDouble("nan", d));
	EXPECT_FALSE(parseDouble("1.0.0", d));
}

TEST(TextFields, FormattingIgnoresTheLocale)
{
	// If a German locale is installed, printf would write "1,5000"; we must not.
	std::setlocale(LC_ALL, "de_DE.UTF-8");
	std::string s;
	appendFixed(s, 1.5, 4);
	s += ' ';
	appendShortest(s, 0.1);
	s += ' ';
	appendInt(s, -7);
	std::setlocale(LC_ALL, "C");
	EXPECT_EQ(s, "1.5000 0.1 -7");
}

TEST(TextFields, LinesAndFields)
{
	LineCursor c("a,b\r\n\nc");
	std::string_view line;
	std::vector<std::string_view> f;
	ASSERT_TRUE(c.next(line));
	splitFields(line, ',', f);
	EXPECT_EQ(f, (std::vector<std::string_view>{ "a", "b" }));
	ASSERT_TRUE(c.next(line));
	EXPECT_EQ(line, "");
	ASSERT_TRUE(c.next(line));
	EXPECT_EQ(line, "c");
	EXPECT_EQ(c.lineNumber(), 3u);
	EXPECT_FALSE(c.next(line));
	splitWhitespace("  1 \t 2  ", f);
	EXPECT_EQ(f, (std::vector<std::string_view>{ "1", "2" }));
}

} // namespace
} // namespace th
