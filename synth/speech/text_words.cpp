#include "synth/speech/text_words.h"

#include <cctype>
#include <cstring>
#include <string_view>

namespace th {

namespace {

enum class Glyph { Other, Apostrophe, Separator };

// Typographic punctuation that word processors and phones put into ordinary
// text: read as the ASCII it stands for ("don’t" is "don't", "yes—no" two
// words). Any other non-ASCII character stays a letter, for espeak-ng.
struct Typographic {
	const char *utf8;
	Glyph glyph;
};
constexpr Typographic kTypographic[] = {
	{ "\u2019", Glyph::Apostrophe }, // right single quotation mark, the usual apostrophe
	{ "\u2018", Glyph::Apostrophe }, // left single quotation mark
	{ "\u02BC", Glyph::Apostrophe }, // modifier letter apostrophe
	{ "\uFF07", Glyph::Apostrophe }, // fullwidth apostrophe
	{ "\u00A0", Glyph::Separator },  // no-break space
	{ "\u2002", Glyph::Separator },  // en space
	{ "\u2003", Glyph::Separator },  // em space
	{ "\u2009", Glyph::Separator },  // thin space
	{ "\u202F", Glyph::Separator },  // narrow no-break space
	{ "\u3000", Glyph::Separator },  // ideographic space
	{ "\u2010", Glyph::Separator },  // hyphen
	{ "\u2011", Glyph::Separator },  // non-breaking hyphen
	{ "\u2012", Glyph::Separator },  // figure dash
	{ "\u2013", Glyph::Separator },  // en dash
	{ "\u2014", Glyph::Separator },  // em dash
	{ "\u2015", Glyph::Separator },  // horizontal bar
	{ "\u2212", Glyph::Separator },  // minus sign
	{ "\u201C", Glyph::Separator },  // left double quotation mark
	{ "\u201D", Glyph::Separator },  // right double quotation mark
	{ "\u201E", Glyph::Separator },  // double low-9 quotation mark
	{ "\u00AB", Glyph::Separator },  // left-pointing double angle quotation mark
	{ "\u00BB", Glyph::Separator },  // right-pointing double angle quotation mark
	{ "\u2026", Glyph::Separator },  // horizontal ellipsis
	{ "\u2022", Glyph::Separator },  // bullet
	{ "\u00B7", Glyph::Separator },  // middle dot
	{ "\uFEFF", Glyph::Separator },  // byte order mark
};

// The typographic character at text[i], with its length in bytes (0: none).
Glyph typographicAt(std::string_view text, size_t i, size_t &length)
{
	for (const Typographic &t : kTypographic) {
		const size_t n = std::strlen(t.utf8);
		if (text.compare(i, n, t.utf8) == 0) {
			length = n;
			return t.glyph;
		}
	}
	length = 0;
	return Glyph::Other;
}

} // namespace

std::vector<std::string> textWords(const std::string &text)
{
	std::vector<std::string> words;
	std::string word;
	auto flush = [&] {
		while (!word.empty() && word.back() == '\'')
			word.pop_back();
		const size_t lead = word.find_first_not_of('\'');
		if (lead != std::string::npos)
			words.push_back(word.substr(lead));
		word.clear();
	};
	for (size_t i = 0; i < text.size(); ++i) {
		const auto u = static_cast<unsigned char>(text[i]);
		if (u >= 0x80) {
			size_t length = 0;
			const Glyph g = typographicAt(text, i, length);
			if (g == Glyph::Apostrophe) {
				word += '\'';
				i += length - 1;
				continue;
			}
			if (g == Glyph::Separator) {
				flush();
				i += length - 1;
				continue;
			}
			word += static_cast<char>(u);
		} else if (std::isalnum(u) || u == '\'') {
			word += static_cast<char>(std::tolower(u));
		} else {
			flush();
		}
	}
	flush();
	return words;
}

} // namespace th
