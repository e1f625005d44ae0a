// Text to words: the one rule the synthesis front end and the aligner share.

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "synth/speech/text_words.h"

namespace th {
namespace {

using Words = std::vector<std::string>;

TEST(TextWordsTest, LowerCasesAndDropsPunctuation)
{
	EXPECT_EQ(textWords("Charlie, did you think to measure the tree?"),
	          (Words{ "charlie", "did", "you", "think", "to", "measure", "the", "tree" }));
	EXPECT_EQ(textWords("  \t\n"), Words{});
	EXPECT_EQ(textWords("R2D2 1984"), (Words{ "r2d2", "1984" }));
}

TEST(TextWordsTest, SplitsHyphenatedWordsAndKeepsInnerApostrophes)
{
	EXPECT_EQ(textWords("a well-known man's 'quote'"),
	          (Words{ "a", "well", "known", "man's", "quote" }));
	EXPECT_EQ(textWords("rock--and--roll"), (Words{ "rock", "and", "roll" }));
}

TEST(TextWordsTest, LeavesNonAsciiToEspeak)
{
	EXPECT_EQ(textWords("caf\xc3\xa9 na\xc3\xafve"), (Words{ "caf\xc3\xa9", "na\xc3\xafve" }));
}

} // namespace
} // namespace th
