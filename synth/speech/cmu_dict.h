#pragma once

// The CMU pronouncing dictionary as pocketsphinx-en-us ships it: one line per
// pronunciation, "word PH PH ...", alternatives as "word(2) ...", phones in
// upper case with or without stress digits. Pronunciations for the aligner, the
// sentence composer and the coverage counts.

#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"
#include "synth/speech/phone_set.h"

namespace th {

using Pronunciation = std::vector<Phone>;

// Where Debian's pocketsphinx-en-us puts it.
inline constexpr std::string_view kCmuDictPath =
        "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";

class CmuDict
{
public:
	// Read and parse `path` (at most 64 MiB). Errors name the file and line.
	static Result<CmuDict> read(const fs::path &path);
	// `source` names the text in error messages.
	static Result<CmuDict> parse(std::string_view text, const std::string &source);

	// The pronunciations of `word` in the dictionary's order ("word" before
	// "word(2)"); empty when the word is absent. Words are matched exactly; the
	// dictionary spells them in lower case.
	std::span<const Pronunciation> find(std::string_view word) const;

	size_t wordCount() const { return entries_.size(); }
	// Every word with its pronunciations, in byte order of the words.
	const std::map<std::string, std::vector<Pronunciation>, std::less<>> &entries() const
	{
		return entries_;
	}

private:
	std::map<std::string, std::vector<Pronunciation>, std::less<>> entries_;
};

} // namespace th
