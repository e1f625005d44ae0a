#include <algorithm>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "synth/speech/phone_set.h"

namespace th {
namespace {

std::string names(std::span<const Phone> phones)
{
	std::string out;
	for (Phone phone : phones)
		out += (out.empty() ? "" : " ") + std::string(phoneName(phone));
	return out;
}

TEST(PhoneSet, HasTheThirtyNineArpabetPhonesAndSil)
{
	const std::string expected =
	        "aa ae ah ao aw ay b ch d dh eh er ey f g hh ih iy jh k l m n ng "
	        "ow oy p r s sh t th uh uw v w y z zh sil";
	ASSERT_EQ(allPhones().size(), static_cast<size_t>(kPhoneCount));
	EXPECT_EQ(names(allPhones()), expected);
	EXPECT_EQ(kSpeechPhoneCount + 1, kPhoneCount);
	EXPECT_EQ(phoneIndex(Phone::Sil), kSpeechPhoneCount);
}

TEST(PhoneSet, NamesAndIndicesRoundTrip)
{
	for (int i = 0; i < kPhoneCount; ++i) {
		Result<Phone> phone = phoneAt(i);
		ASSERT_TRUE(phone.ok());
		EXPECT_EQ(phoneIndex(*phone), i);
		Result<Phone> byName = phoneFromName(phoneName(*phone));
		ASSERT_TRUE(byName.ok()) << phoneName(*phone);
		EXPECT_EQ(*byName, *phone);
	}
	EXPECT_FALSE(phoneAt(-1).ok());
	EXPECT_FALSE(phoneAt(kPhoneCount).ok());
	EXPECT_EQ(phoneAt(kPhoneCount).error().code(), ErrorCode::InvalidArgument);
}

TEST(PhoneSet, NameLookupIsExactLowerCase)
{
	EXPECT_EQ(phoneFromName("sil").value(), Phone::Sil);
	EXPECT_EQ(phoneFromName("zh").value(), Phone::Zh);
	for (const char *bad : { "AA", "Sil", "", "ax", "aa ", "h" }) {
		Result<Phone> phone = phoneFromName(bad);
		ASSERT_FALSE(phone.ok()) << bad;
		EXPECT_EQ(phone.error().code(), ErrorCode::NotFound);
		EXPECT_NE(phone.error().message().find("not an ARPAbet phone"), std::string::npos);
	}
}

TEST(PhoneSet, IpaIsDistinctPerPhone)
{
	std::set<std::string_view> seen;
	for (Phone phone : allPhones()) {
		EXPECT_FALSE(phoneIpa(phone).empty()) << phoneName(phone);
		EXPECT_TRUE(seen.insert(phoneIpa(phone)).second) << phoneName(phone);
	}
	EXPECT_EQ(phoneIpa(Phone::Sh), "ʃ");
	EXPECT_EQ(phoneIpa(Phone::Ng), "ŋ");
	EXPECT_EQ(phoneIpa(Phone::Ch), "tʃ");
}

TEST(PhoneSet, Classes)
{
	auto members = [](PhoneClass cls) {
		std::vector<Phone> phones;
		for (Phone phone : allPhones()) {
			if (phoneClass(phone) == cls)
				phones.push_back(phone);
		}
		return names(phones);
	};
	EXPECT_EQ(members(PhoneClass::Vowel), "aa ae ah ao aw ay eh er ey ih iy ow oy uh uw");
	EXPECT_EQ(members(PhoneClass::Stop), "b d g k p t");
	EXPECT_EQ(members(PhoneClass::Fricative), "dh f hh s sh th v z zh");
	EXPECT_EQ(members(PhoneClass::Affricate), "ch jh");
	EXPECT_EQ(members(PhoneClass::Nasal), "m n ng");
	EXPECT_EQ(members(PhoneClass::Liquid), "l r");
	EXPECT_EQ(members(PhoneClass::Glide), "w y");
	EXPECT_EQ(members(PhoneClass::Silence), "sil");
	EXPECT_EQ(phoneClassName(PhoneClass::Affricate), "affricate");
	EXPECT_EQ(phoneClassName(PhoneClass::Silence), "silence");
}

TEST(PhoneSet, FromCmuStripsStressAndIgnoresCase)
{
	EXPECT_EQ(fromCmu("AH0").value(), Phone::Ah);
	EXPECT_EQ(fromCmu("ER1").value(), Phone::Er);
	EXPECT_EQ(fromCmu("EY2").value(), Phone::Ey);
	EXPECT_EQ(fromCmu("SH").value(), Phone::Sh);
	EXPECT_EQ(fromCmu("zh").value(), Phone::Zh);
	EXPECT_EQ(fromCmu("SIL").value(), Phone::Sil);
	for (const char *bad : { "", "0", "AX", "AH3", "AH00", "X", "DX" }) {
		Result<Phone> phone = fromCmu(bad);
		ASSERT_FALSE(phone.ok()) << bad;
		EXPECT_EQ(phone.error().code(), ErrorCode::NotFound);
		EXPECT_NE(phone.error().message().find("'" + std::string(bad) + "'"),
		          std::string::npos);
	}
}

TEST(PhoneSet, EspeakTableIsSortedAndUnique)
{
	std::vector<std::string_view> mnemonics = espeakMnemonics();
	ASSERT_GT(mnemonics.size(), 60u);
	EXPECT_TRUE(std::adjacent_find(mnemonics.begin(), mnemonics.end(),
	                               [](std::string_view a, std::string_view b) {
		                               return !(a < b);
	                               }) == mnemonics.end())
	        << "the table must be strictly sorted for binary search";
	for (std::string_view mnemonic : mnemonics)
		EXPECT_TRUE(fromEspeak(mnemonic).ok()) << mnemonic;
}

TEST(PhoneSet, EspeakMappings)
{
	auto map = [](std::string_view mnemonic) {
		Result<std::span<const Phone>> phones = fromEspeak(mnemonic);
		return phones ? names(*phones) : "error: " + phones.error().message();
	};
	EXPECT_EQ(map("@"), "ah");
	EXPECT_EQ(map("3:"), "er");
	EXPECT_EQ(map("aI"), "ay");
	EXPECT_EQ(map("tS"), "ch");
	EXPECT_EQ(map("dZ"), "jh");
	EXPECT_EQ(map("0"), "aa");
	EXPECT_EQ(map("?"), "t");
	EXPECT_EQ(map("n-"), "ah n");
	EXPECT_EQ(map("@L"), "ah l");
	EXPECT_EQ(map("@2"), "ah");
	EXPECT_EQ(map("A@"), "aa r");
	EXPECT_EQ(map("e@"), "eh r");
	EXPECT_EQ(map("aI3"), "ay er");
	EXPECT_EQ(map("O2"), "ao");
	EXPECT_EQ(map("t#"), "t");
	EXPECT_EQ(map("Z"), "zh");
	EXPECT_EQ(map(";"), "");
	EXPECT_EQ(map("_"), "sil");
	EXPECT_EQ(map("_:"), "sil");
	EXPECT_EQ(map("_!!"), "sil"); // any pause
	EXPECT_EQ(map("Q"), "error: espeak-ng phoneme 'Q' has no ARPAbet mapping");
	EXPECT_EQ(fromEspeak("").error().code(), ErrorCode::NotFound);
	EXPECT_EQ(fromEspeak("a@").error().code(), ErrorCode::NotFound);
}

TEST(PhoneSet, EspeakNeverMapsSpeechToSilence)
{
	for (std::string_view mnemonic : espeakMnemonics()) {
		std::span<const Phone> phones = fromEspeak(mnemonic).value();
		bool pause = mnemonic.front() == '_';
		for (Phone phone : phones)
			EXPECT_EQ(phone == Phone::Sil, pause) << mnemonic;
		EXPECT_LE(phones.size(), 2u);
	}
}

} // namespace
} // namespace th
