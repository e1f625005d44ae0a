#include "synth/speech/text_words.h"

#include <cctype>

namespace th {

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
	for (char c : text) {
		const auto u = static_cast<unsigned char>(c);
		if (std::isalnum(u) || u >= 0x80 || c == '\'')
			word += static_cast<char>(std::tolower(u));
		else
			flush();
	}
	flush();
	return words;
}

} // namespace th
