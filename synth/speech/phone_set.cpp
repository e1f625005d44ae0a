#include "synth/speech/phone_set.h"

#include <algorithm>
#include <string>

namespace th {

namespace {

struct PhoneInfo {
	std::string_view name;
	std::string_view ipa;
	PhoneClass phoneClass;
};

using enum PhoneClass;

// Indexed by Phone. IPA after the CMU dictionary's conventions for American
// English (ah as the stressed /ʌ/, er as /ɝ/).
constexpr std::array<PhoneInfo, kPhoneCount> kPhones = { {
	{ "aa", "ɑ", Vowel },      { "ae", "æ", Vowel },      { "ah", "ʌ", Vowel },
	{ "ao", "ɔ", Vowel },      { "aw", "aʊ", Vowel },     { "ay", "aɪ", Vowel },
	{ "b", "b", Stop },        { "ch", "tʃ", Affricate }, { "d", "d", Stop },
	{ "dh", "ð", Fricative },  { "eh", "ɛ", Vowel },      { "er", "ɝ", Vowel },
	{ "ey", "eɪ", Vowel },     { "f", "f", Fricative },   { "g", "ɡ", Stop },
	{ "hh", "h", Fricative },  { "ih", "ɪ", Vowel },      { "iy", "i", Vowel },
	{ "jh", "dʒ", Affricate }, { "k", "k", Stop },        { "l", "l", Liquid },
	{ "m", "m", Nasal },       { "n", "n", Nasal },       { "ng", "ŋ", Nasal },
	{ "ow", "oʊ", Vowel },     { "oy", "ɔɪ", Vowel },     { "p", "p", Stop },
	{ "r", "ɹ", Liquid },      { "s", "s", Fricative },   { "sh", "ʃ", Fricative },
	{ "t", "t", Stop },        { "th", "θ", Fricative },  { "uh", "ʊ", Vowel },
	{ "uw", "u", Vowel },      { "v", "v", Fricative },   { "w", "w", Glide },
	{ "y", "j", Glide },       { "z", "z", Fricative },   { "zh", "ʒ", Fricative },
	{ "sil", "_", Silence },
} };

constexpr std::array<Phone, kPhoneCount> makeAllPhones()
{
	std::array<Phone, kPhoneCount> phones{};
	for (int i = 0; i < kPhoneCount; ++i)
		phones[static_cast<size_t>(i)] = static_cast<Phone>(i);
	return phones;
}

constexpr std::array<Phone, kPhoneCount> kAllPhones = makeAllPhones();

// espeak-ng's en-us phoneme mnemonics (phsource/ph_english, ph_english_us and the
// base tables they import) mapped to ARPAbet the way the CMU dictionary spells
// the same words; checked word by word against cmudict-en-us and over the whole
// fixture sentence set (tests/synth/phone_set_test.cpp, espeak_tts_test.cpp).
// Choices that are not one-to-one:
//  - r-coloured vowels carry their r ("A@" car -> aa r, "e@" air -> eh r); when
//    espeak also emits the r (before a vowel: "e@ r" aaron), EspeakTts drops the
//    second one, as CMU has a single R;
//  - syllabic consonants get the schwa CMU writes ("n-" button -> ah n,
//    "@L" bottle -> ah l);
//  - the glottal stop stands for t ("?" in button, CMU T), the flap for t
//    ("t#" city, CMU T), the velar fricative for k ("x" Bach, CMU K);
//  - ";" is the palatal off-glide espeak appends to i-vowels before a vowel
//    ("i: ;" in aaliyah); CMU has no phone for it, so it maps to none and its
//    time joins the vowel before it.
struct EspeakEntry {
	std::string_view mnemonic;
	std::array<Phone, 2> phones;
	uint8_t count;
};

using enum Phone;

// Sorted by mnemonic (byte order) for binary search; the test checks the order.
constexpr EspeakEntry kEspeak[] = {
	{ "0", { Aa }, 1 },       // hot
	{ "02", { Ah }, 1 },      // becomes V in en-us
	{ "3", { Er }, 1 },       // butter (unstressed)
	{ "3:", { Er }, 1 },      // bird
	{ ";", {}, 0 },           // palatal off-glide, part of the vowel before
	{ "?", { T }, 1 },        // glottal stop for t: button
	{ "@", { Ah }, 1 },       // schwa
	{ "@-", { Ah }, 1 },      // epenthetic schwa: angling
	{ "@2", { Ah }, 1 },      // the
	{ "@5", { Ah }, 1 },      // to (weak)
	{ "@L", { Ah, L }, 2 },   // syllabic l: bottle
	{ "A#", { Aa }, 1 },      // dance (en-us A:)
	{ "A:", { Aa }, 1 },      // father
	{ "A@", { Aa, R }, 2 },   // car
	{ "A~", { Aa }, 1 },      // blanc (nasalised loan vowel)
	{ "C", { Hh }, 1 },       // huge (palatal fricative)
	{ "D", { Dh }, 1 },       // this
	{ "E", { Eh }, 1 },       // bed
	{ "E#", { Eh }, 1 },      // reducible e
	{ "E2", { Eh }, 1 },      // unreduced e
	{ "I", { Ih }, 1 },       // bit
	{ "I#", { Ih }, 1 },      // reduced i: roses
	{ "I2", { Ih }, 1 },      // unstressed i: intend
	{ "I2#", { Ih }, 1 },     // -ed adjectives
	{ "IR", { Er }, 1 },      // split 3: (Scottish; not en-us, kept for safety)
	{ "N", { Ng }, 1 },       // sing
	{ "O", { Ao }, 1 },       // (en-us) law
	{ "O2", { Ao }, 1 },      // off
	{ "O:", { Ao }, 1 },      // thought
	{ "O@", { Ao, R }, 2 },   // door
	{ "OI", { Oy }, 1 },      // boy
	{ "O~", { Ao }, 1 },      // nasalised loan vowel
	{ "S", { Sh }, 1 },       // ship
	{ "T", { Th }, 1 },       // thin
	{ "U", { Uh }, 1 },       // foot
	{ "U@", { Uh, R }, 2 },   // tour
	{ "V", { Ah }, 1 },       // strut
	{ "VR", { Er }, 1 },      // split 3: (Scottish; not en-us, kept for safety)
	{ "W", { W }, 1 },        // which (voiceless w)
	{ "Z", { Zh }, 1 },       // measure
	{ "_", { Sil }, 1 },      // clause end
	{ "_!", { Sil }, 1 },     // short pause
	{ "_:", { Sil }, 1 },     // pause
	{ "_^_", { Sil }, 1 },    // language switch
	{ "_|", { Sil }, 1 },     // short pause
	{ "a", { Ae }, 1 },       // trap
	{ "a#", { Ah }, 1 },      // about
	{ "a#2", { Ah }, 1 },     // an
	{ "a2", { Ae }, 1 },      // unreduced a
	{ "aI", { Ay }, 1 },      // price
	{ "aI3", { Ay, Er }, 2 }, // fire
	{ "aI@", { Ay, Ah }, 2 }, // science
	{ "aU", { Aw }, 1 },      // mouth
	{ "aU3", { Aw, Er }, 2 }, // hour
	{ "aU@", { Aw, Er }, 2 }, // hour
	{ "aa", { Ae }, 1 },      // bath (en-us /æ/)
	{ "b", { B }, 1 },        { "d", { D }, 1 },
	{ "d#", { D }, 1 },     // -ed after a voiced sound
	{ "dZ", { Jh }, 1 },    // judge
	{ "e", { Ey }, 1 },     // loan vowel
	{ "e#", { Eh }, 1 },    // explore
	{ "e:", { Ey }, 1 },    // loan vowel
	{ "e@", { Eh, R }, 2 }, // square
	{ "eI", { Ey }, 1 },    // face
	{ "f", { F }, 1 },        { "g", { G }, 1 },
	{ "h", { Hh }, 1 },       { "i", { Iy }, 1 }, // happy
	{ "i:", { Iy }, 1 },                          // fleece
	{ "i@", { Iy, Ah }, 2 },                      // idea
	{ "i@3", { Ih, R }, 2 },                      // near
	{ "j", { Y }, 1 },        { "k", { K }, 1 },
	{ "l", { L }, 1 },        { "l#", { L }, 1 },     // l after a consonant
	{ "l/", { L }, 1 },       { "l/2", { L }, 1 },    // dark l
	{ "m", { M }, 1 },        { "m-", { Ah, M }, 2 }, // syllabic m
	{ "n", { N }, 1 },        { "n-", { Ah, N }, 2 }, // syllabic n: button
	{ "o", { Ow }, 1 },                               // loan vowel
	{ "o:", { Ow }, 1 },                              // loan vowel
	{ "o@", { Ao, R }, 2 },                           // north
	{ "oU", { Ow }, 1 },                              // goat
	{ "oU#", { Ow }, 1 },                             // reducible o
	{ "p", { P }, 1 },        { "r", { R }, 1 },
	{ "r-", { R }, 1 }, // linking r
	{ "r/", { R }, 1 }, // r not before a vowel
	{ "s", { S }, 1 },        { "t", { T }, 1 },
	{ "t#", { T }, 1 },                           // flap: city
	{ "t2", { T }, 1 },                           // t that does not flap
	{ "tS", { Ch }, 1 },      { "u", { Uw }, 1 }, // unstressed u
	{ "u:", { Uw }, 1 },                          // goose
	{ "v", { V }, 1 },        { "w", { W }, 1 },
	{ "w#", { W }, 1 },                           // voiceless w
	{ "x", { K }, 1 },                            // loch, Bach
	{ "z", { Z }, 1 },        { "z#", { Z }, 1 }, // -s after a voiced sound
	{ "z/2", { Z }, 1 },                          // 's suffix
};

bool entryLess(const EspeakEntry &entry, std::string_view mnemonic)
{
	return entry.mnemonic < mnemonic;
}

} // namespace

Result<Phone> phoneAt(int index)
{
	if (index < 0 || index >= kPhoneCount)
		return Error(ErrorCode::InvalidArgument, "phone index " + std::to_string(index) +
		                                                 " is outside [0, " +
		                                                 std::to_string(kPhoneCount) + ")");
	return static_cast<Phone>(index);
}

std::span<const Phone> allPhones()
{
	return kAllPhones;
}

std::string_view phoneName(Phone phone)
{
	return kPhones[static_cast<size_t>(phone)].name;
}

Result<Phone> phoneFromName(std::string_view name)
{
	for (int i = 0; i < kPhoneCount; ++i) {
		if (kPhones[static_cast<size_t>(i)].name == name)
			return static_cast<Phone>(i);
	}
	return Error(ErrorCode::NotFound, "'" + std::string(name) + "' is not an ARPAbet phone");
}

std::string_view phoneIpa(Phone phone)
{
	return kPhones[static_cast<size_t>(phone)].ipa;
}

PhoneClass phoneClass(Phone phone)
{
	return kPhones[static_cast<size_t>(phone)].phoneClass;
}

std::string_view phoneClassName(PhoneClass cls)
{
	switch (cls) {
	case Vowel:
		return "vowel";
	case Stop:
		return "stop";
	case Fricative:
		return "fricative";
	case Affricate:
		return "affricate";
	case Nasal:
		return "nasal";
	case Liquid:
		return "liquid";
	case Glide:
		return "glide";
	case Silence:
		return "silence";
	}
	return "unknown";
}

Result<Phone> fromCmu(std::string_view cmu)
{
	std::string name(cmu);
	// CMU marks vowel stress with a trailing 0, 1 or 2 (AH0, ER1).
	if (!name.empty() && name.back() >= '0' && name.back() <= '2')
		name.pop_back();
	for (char &c : name) {
		if (c >= 'A' && c <= 'Z')
			c = static_cast<char>(c - 'A' + 'a');
	}
	Result<Phone> phone = phoneFromName(name);
	if (!phone)
		return Error(ErrorCode::NotFound,
		             "'" + std::string(cmu) + "' is not a CMU dictionary phone");
	return phone;
}

Result<std::span<const Phone>> fromEspeak(std::string_view mnemonic)
{
	const auto *end = std::end(kEspeak);
	const auto *it = std::lower_bound(std::begin(kEspeak), end, mnemonic, entryLess);
	if (it != end && it->mnemonic == mnemonic)
		return std::span<const Phone>(it->phones.data(), it->count);
	// espeak-ng names every pause "_" plus a length or kind mark.
	if (!mnemonic.empty() && mnemonic.front() == '_')
		return std::span<const Phone>(&kAllPhones[phoneIndex(Sil)], 1);
	return Error(ErrorCode::NotFound,
	             "espeak-ng phoneme '" + std::string(mnemonic) + "' has no ARPAbet mapping");
}

std::vector<std::string_view> espeakMnemonics()
{
	std::vector<std::string_view> names;
	for (const EspeakEntry &entry : kEspeak)
		names.push_back(entry.mnemonic);
	return names;
}

} // namespace th
