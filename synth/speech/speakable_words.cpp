#include "synth/speech/speakable_words.h"

#include <cctype>

#include "synth/speech/text_words.h"

namespace th {

Result<SpeakableWords> checkSpeakableWords(const std::string &text, const CmuDict *dictionary)
{
	SpeakableWords out;
	out.words = textWords(text);
	if (out.words.empty())
		return Error{ ErrorCode::InvalidArgument,
			      "the text has no words to speak (\"" + text + "\")" };
	if (!dictionary)
		return out;
	for (const std::string &w : out.words) {
		if (!dictionary->find(w).empty())
			continue;
		bool english = true;
		for (unsigned char c : w)
			english = english && (std::isalnum(c) || c == '\'');
		if (!english)
			return Error{
				ErrorCode::InvalidArgument,
				"unknown word \"" + w +
				        "\": not in the CMU dictionary, and not written in English "
				        "letters for espeak-ng to sound out"
			};
		out.soundedOut.push_back(w);
	}
	return out;
}

} // namespace th
