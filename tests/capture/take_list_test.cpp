// The text readers of the corpus commands: transcripts, take lists and the
// prompt lists `record` reads (every reader bounded and its faults
// named; the fuzz target transcript_fuzz runs the same readers).

#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "capture/take_list.h"
#include "temp_dir.h"

namespace th {
namespace {

std::string messageOf(const Result<std::vector<Prompt>> &r)
{
	return r ? std::string("(accepted)") : r.error().message();
}

TEST(PromptListTest, ReadsPromptsWithAndWithoutTakeIds)
{
	Result<std::vector<Prompt>> p =
	        parsePromptList("# session 1\n"
	                        "The birch canoe slid on the smooth planks.\r\n"
	                        "\n"
	                        "  \t \n"
	                        "s0042\tGlue the sheet   to the\tdark blue background.\n"
	                        "Don’t say “hello”",
	                        "prompts.txt");
	ASSERT_TRUE(p) << p.error().message();
	ASSERT_EQ(p->size(), 3u);
	EXPECT_EQ((*p)[0].id, "");
	EXPECT_EQ((*p)[0].text, "The birch canoe slid on the smooth planks.");
	EXPECT_EQ((*p)[0].line, 2);
	EXPECT_EQ((*p)[1].id, "s0042");
	EXPECT_EQ((*p)[1].text, "Glue the sheet to the dark blue background.");
	EXPECT_EQ((*p)[1].line, 5);
	EXPECT_EQ((*p)[2].text, "Don’t say “hello”");
}

TEST(PromptListTest, RefusesFaultsNamingTheLine)
{
	const struct {
		std::string text, needle;
	} cases[] = {
		{ "", "prompts.txt: no prompts" },
		{ "# only a comment\n\n", "prompts.txt: no prompts" },
		{ "ok\n../../etc\tescape\n", "prompts.txt:2: \"../../etc\" is not a take id" },
		{ "\tno id\n", "prompts.txt:1: \"\" is not a take id" },
		{ "a\tone\na\ttwo\n", "prompts.txt:2: take a is prompted twice" },
		{ "a\t   \n", "prompts.txt:1: the prompt is empty" },
		{ "bad \xff\xfe bytes\n", "prompts.txt:1: the line is not UTF-8 text" },
		{ std::string(kMaxPromptBytes + 1, 'a') + "\n",
		  "prompts.txt:1: the prompt is longer" },
	};
	for (const auto &c : cases) {
		const Result<std::vector<Prompt>> p = parsePromptList(c.text, "prompts.txt");
		EXPECT_NE(messageOf(p).find(c.needle), std::string::npos)
		        << "for " << c.text.substr(0, 40) << ": " << messageOf(p);
	}
	// Long but within bounds: accepted.
	EXPECT_TRUE(parsePromptList(std::string(kMaxPromptBytes, 'a'), "p"));
}

TEST(PromptListTest, BoundsTheNumberOfPrompts)
{
	std::string many;
	for (size_t i = 0; i < kMaxPrompts; ++i)
		many += "a\n";
	EXPECT_TRUE(parsePromptList(many, "p"));
	many += "one more\n";
	EXPECT_NE(messageOf(parsePromptList(many, "p")).find("p:10001: more than 10000 prompts"),
	          std::string::npos)
	        << messageOf(parsePromptList(many, "p"));
}

TEST(PromptListTest, ReadsAFileAndRefusesAnOversizedOne)
{
	test::TempDir dir;
	{
		std::ofstream(dir / "p.txt") << "one\ntwo\n";
		std::ofstream big(dir / "big.txt");
		big << std::string(kMaxPromptListBytes + 1, '#');
	}
	Result<std::vector<Prompt>> p = readPromptList(dir / "p.txt");
	ASSERT_TRUE(p) << p.error().message();
	EXPECT_EQ(p->size(), 2u);
	const Result<std::vector<Prompt>> big = readPromptList(dir / "big.txt");
	ASSERT_FALSE(big);
	EXPECT_NE(big.error().message().find((dir / "big.txt").string()), std::string::npos)
	        << big.error().message();
	EXPECT_FALSE(readPromptList(dir / "none.txt"));
}

TEST(TranscriptTest, NormalisesAndRefusesEmptyOrForeignText)
{
	EXPECT_EQ(normaliseTranscript("  one\ttwo\r\n three  "), "one two three");
	test::TempDir dir;
	{
		std::ofstream(dir / "t.txt") << "Hello\n  world\n";
		std::ofstream(dir / "blank.txt") << " \n\t\n";
		std::ofstream(dir / "latin1.txt") << "caf\xe9\n";
	}
	Result<std::string> t = readTranscriptFile(dir / "t.txt");
	ASSERT_TRUE(t) << t.error().message();
	EXPECT_EQ(*t, "Hello world");
	Result<std::string> blank = readTranscriptFile(dir / "blank.txt");
	ASSERT_FALSE(blank);
	EXPECT_NE(blank.error().message().find("the transcript is empty"), std::string::npos);
	Result<std::string> latin1 = readTranscriptFile(dir / "latin1.txt");
	ASSERT_FALSE(latin1);
	EXPECT_NE(latin1.error().message().find("not UTF-8"), std::string::npos);
}

} // namespace
} // namespace th
