#pragma once

// The one phone set of the project: ARPAbet's 39 phones plus "sil", named in
// lower case as they appear in HTK label files (platform/htk_label.h). The
// pronunciation dictionary (CMU), the aligner, the TTS front end (espeak-ng)
// and the codebook all speak in these phones.

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "platform/error.h"

namespace th {

// In ARPAbet's alphabetical order, then silence; the value is the phone's index.
enum class Phone : uint8_t {
	Aa,
	Ae,
	Ah,
	Ao,
	Aw,
	Ay,
	B,
	Ch,
	D,
	Dh,
	Eh,
	Er,
	Ey,
	F,
	G,
	Hh,
	Ih,
	Iy,
	Jh,
	K,
	L,
	M,
	N,
	Ng,
	Ow,
	Oy,
	P,
	R,
	S,
	Sh,
	T,
	Th,
	Uh,
	Uw,
	V,
	W,
	Y,
	Z,
	Zh,
	Sil,
};

constexpr int kSpeechPhoneCount = 39; // the ARPAbet phones, indices 0..38
constexpr int kPhoneCount = 40;       // plus sil

enum class PhoneClass { Vowel, Stop, Fricative, Affricate, Nasal, Liquid, Glide, Silence };

constexpr int phoneIndex(Phone phone)
{
	return static_cast<int>(phone);
}

// The phone with index `index`; InvalidArgument outside [0, kPhoneCount).
Result<Phone> phoneAt(int index);

// All 40 phones in index order (sil last).
std::span<const Phone> allPhones();

// "aa" ... "zh", "sil".
std::string_view phoneName(Phone phone);
// Exact lower-case name as in HTK label files; NotFound for anything else.
Result<Phone> phoneFromName(std::string_view name);

// IPA spelling for display ("ʃ" for sh); sil is "_".
std::string_view phoneIpa(Phone phone);

PhoneClass phoneClass(Phone phone);

// /p b m/: made with the lips pressed together.
constexpr bool isBilabial(Phone phone)
{
	return phone == Phone::P || phone == Phone::B || phone == Phone::M;
}
std::string_view phoneClassName(PhoneClass cls);

// A CMU dictionary phone ("AH0", "SH", "sil"): case-insensitive, stress digit
// stripped. NotFound for anything that is not an ARPAbet phone or SIL.
Result<Phone> fromCmu(std::string_view cmu);

// The ARPAbet phones that one espeak-ng phoneme mnemonic (en-us voice, ASCII
// names as in espeakEVENT_PHONEME events) stands for: usually one, two for
// r-coloured and syllabic phonemes ("A@" -> aa r, "n-" -> ah n), none for ";"
// (a palatal off-glide that belongs to the vowel before it), sil for every pause
// ("_", "_:", "_!", ...). NotFound for a mnemonic without a mapping.
Result<std::span<const Phone>> fromEspeak(std::string_view mnemonic);

// Every espeak-ng mnemonic that fromEspeak() knows, sorted.
std::vector<std::string_view> espeakMnemonics();

} // namespace th
