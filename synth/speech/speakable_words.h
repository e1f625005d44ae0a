#pragma once

// What `synth --text` may say. espeak-ng pronounces any string, spelling out
// what it does not know letter by letter; a word that is neither in the CMU
// dictionary nor written in English letters (digits and apostrophes allowed)
// is refused rather than read out as a list of character names.

#include <string>
#include <vector>

#include "platform/error.h"
#include "synth/speech/cmu_dict.h"

namespace th {

struct SpeakableWords {
	std::vector<std::string> words;      // the text's words (textWords)
	std::vector<std::string> soundedOut; // not in the dictionary: letter-to-sound rules
};

// The words of `text`, checked against `dictionary` (null: not checked).
// InvalidArgument for a text without words, or with a word the dictionary
// lacks that is not written in English letters (the error names it).
Result<SpeakableWords> checkSpeakableWords(const std::string &text, const CmuDict *dictionary);

} // namespace th
