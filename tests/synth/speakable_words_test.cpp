// What synth --text may say: words the dictionary has, English-lettered words
// espeak-ng sounds out (listed), and a refusal for anything else.

#include <gtest/gtest.h>

#include "synth/speech/speakable_words.h"

namespace th {
namespace {

CmuDict smallDictionary()
{
	Result<CmuDict> dict =
	        CmuDict::parse("read R EH D\nthe DH AH0\nbook B UH K\n", "test.dict");
	EXPECT_TRUE(dict) << dict.error().message();
	return std::move(*dict);
}

TEST(SpeakableWords, ListsTheWordsTheDictionaryLacksButEspeakCanSoundOut)
{
	const CmuDict dict = smallDictionary();
	Result<SpeakableWords> w = checkSpeakableWords("Read the zorblax book, R2D2!", &dict);
	ASSERT_TRUE(w) << w.error().message();
	EXPECT_EQ(w->words, (std::vector<std::string>{ "read", "the", "zorblax", "book", "r2d2" }));
	EXPECT_EQ(w->soundedOut, (std::vector<std::string>{ "zorblax", "r2d2" }));
}

TEST(SpeakableWords, RefusesNoWordsAndWordsNotInEnglishLetters)
{
	const CmuDict dict = smallDictionary();
	Result<SpeakableWords> none = checkSpeakableWords("  ... !", &dict);
	ASSERT_FALSE(none);
	EXPECT_EQ(none.error().code(), ErrorCode::InvalidArgument);
	Result<SpeakableWords> greek = checkSpeakableWords("read the λόγος", &dict);
	ASSERT_FALSE(greek);
	EXPECT_NE(greek.error().message().find("λόγος"), std::string::npos)
	        << greek.error().message();
	// Without a dictionary the words are only split.
	Result<SpeakableWords> unchecked = checkSpeakableWords("read the λόγος", nullptr);
	ASSERT_TRUE(unchecked);
	EXPECT_TRUE(unchecked->soundedOut.empty());
	EXPECT_EQ(unchecked->words.size(), 3u);
}

} // namespace
} // namespace th
