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

TEST(TextWordsTest, ReadsTypographicPunctuationAsItsAsciiForm)
{
	// What a word processor or a phone's keyboard makes of "don't" and of dashes.
	EXPECT_EQ(textWords("Don\u2019t \u2018quote\u2019 me"), (Words{ "don't", "quote", "me" }));
	EXPECT_EQ(textWords("yes\u2014no\u2013maybe\u2026 \u201Cfine\u201D"),
	          (Words{ "yes", "no", "maybe", "fine" }));
	EXPECT_EQ(textWords("two\u00A0words\u202Fhere"), (Words{ "two", "words", "here" }));
	EXPECT_EQ(textWords("hello,world"), (Words{ "hello", "world" }));
	// A lone continuation byte or a truncated sequence stays part of its word.
	EXPECT_EQ(textWords("ab\xe2\x80"), (Words{ "ab\xe2\x80" }));
}

} // namespace
} // namespace th
