#include <gtest/gtest.h>

#include "synth/speech/cmu_dict.h"

namespace th {
namespace {

std::string names(const Pronunciation &phones)
{
	std::string out;
	for (Phone phone : phones)
		out += (out.empty() ? "" : " ") + std::string(phoneName(phone));
	return out;
}

TEST(CmuDict, ParsesAlternativesInOrder)
{
	Result<CmuDict> dict = CmuDict::parse("read R EH D\n"
	                                      "bob B AA1 B\r\n"
	                                      "\n"
	                                      "read(2) R IY1 D\n"
	                                      "  the   DH AH0  \n"
	                                      "the(2) DH IY0\n"
	                                      "o'clock AH0 K L AA1 K\n",
	                                      "test.dict");
	ASSERT_TRUE(dict.ok()) << dict.error().message();
	EXPECT_EQ(dict->wordCount(), 4u);
	ASSERT_EQ(dict->find("read").size(), 2u);
	EXPECT_EQ(names(dict->find("read")[0]), "r eh d");
	EXPECT_EQ(names(dict->find("read")[1]), "r iy d");
	ASSERT_EQ(dict->find("bob").size(), 1u);
	EXPECT_EQ(names(dict->find("bob")[0]), "b aa b");
	EXPECT_EQ(names(dict->find("the")[1]), "dh iy");
	EXPECT_EQ(names(dict->find("o'clock")[0]), "ah k l aa k");
	EXPECT_TRUE(dict->find("Bob").empty());
	EXPECT_TRUE(dict->find("read(2)").empty());
	EXPECT_TRUE(dict->find("").empty());
}

TEST(CmuDict, RejectsMalformedLinesNamingSourceAndLine)
{
	struct Case {
		const char *text;
		const char *expected;
	} cases[] = {
		{ "bob B AA B\nalone\n", "test.dict:2: word 'alone' has no phones" },
		{ "bob B AA B\nbad B QQ B\n",
		  "test.dict:2: word 'bad': 'QQ' is not an ARPAbet phone" },
		{ "quiet SIL\n", "test.dict:1: word 'quiet': 'SIL' is not an ARPAbet phone" },
		{ "", "test.dict: no pronunciations" },
		{ "\n\n", "test.dict: no pronunciations" },
	};
	for (const Case &c : cases) {
		Result<CmuDict> dict = CmuDict::parse(c.text, "test.dict");
		ASSERT_FALSE(dict.ok()) << c.text;
		EXPECT_EQ(dict.error().code(), ErrorCode::Corrupt);
		EXPECT_EQ(dict.error().message(), c.expected);
	}
}

TEST(CmuDict, MissingFileIsAnError)
{
	Result<CmuDict> dict = CmuDict::read("/nonexistent/cmudict.dict");
	ASSERT_FALSE(dict.ok());
	EXPECT_NE(dict.error().message().find("/nonexistent/cmudict.dict"), std::string::npos);
}

TEST(CmuDict, ReadsPocketsphinxDictionary)
{
	if (!fs::exists(fs::path(kCmuDictPath)))
		GTEST_SKIP() << kCmuDictPath << " is absent (Debian package pocketsphinx-en-us)";
	Result<CmuDict> dict = CmuDict::read(fs::path(kCmuDictPath));
	ASSERT_TRUE(dict.ok()) << dict.error().message();
	EXPECT_GT(dict->wordCount(), 100000u);
	EXPECT_EQ(names(dict->find("measure").front()), "m eh zh er");
	EXPECT_EQ(dict->find("the").size(), 2u);
}

} // namespace
} // namespace th
