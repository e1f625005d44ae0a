#include "synth/speech/cmu_dict.h"

namespace th {

Result<CmuDict> CmuDict::read(const fs::path &path)
{
	Result<std::string> text = readFile(path, uint64_t{ 64 } << 20);
	if (!text)
		return text.error();
	return parse(*text, path.string());
}

Result<CmuDict> CmuDict::parse(std::string_view text, const std::string &source)
{
	CmuDict dict;
	size_t lineNumber = 0;
	while (!text.empty()) {
		size_t newline = text.find('\n');
		std::string_view line = text.substr(0, newline);
		text = newline == std::string_view::npos ? std::string_view()
		                                         : text.substr(newline + 1);
		++lineNumber;
		if (!line.empty() && line.back() == '\r')
			line.remove_suffix(1);
		auto fault = [&](const std::string &what) {
			return Error(ErrorCode::Corrupt,
			             source + ":" + std::to_string(lineNumber) + ": " + what);
		};

		std::vector<std::string_view> fields;
		size_t pos = 0;
		while (pos < line.size()) {
			size_t begin = line.find_first_not_of(" \t", pos);
			if (begin == std::string_view::npos)
				break;
			size_t end = line.find_first_of(" \t", begin);
			if (end == std::string_view::npos)
				end = line.size();
			fields.push_back(line.substr(begin, end - begin));
			pos = end;
		}
		if (fields.empty())
			continue;
		if (fields.size() < 2)
			return fault("word '" + std::string(fields[0]) + "' has no phones");

		// "word(2)" is the second pronunciation of "word".
		std::string_view word = fields[0];
		if (size_t paren = word.find('(');
		    paren != std::string_view::npos && paren > 0 && word.back() == ')')
			word = word.substr(0, paren);

		Pronunciation pronunciation;
		for (size_t i = 1; i < fields.size(); ++i) {
			Result<Phone> phone = fromCmu(fields[i]);
			if (!phone || *phone == Phone::Sil)
				return fault("word '" + std::string(fields[0]) + "': '" +
				             std::string(fields[i]) + "' is not an ARPAbet phone");
			pronunciation.push_back(*phone);
		}
		auto it = dict.entries_.find(word);
		if (it == dict.entries_.end())
			it = dict.entries_.emplace(std::string(word), std::vector<Pronunciation>{})
			             .first;
		it->second.push_back(std::move(pronunciation));
	}
	if (dict.entries_.empty())
		return Error(ErrorCode::Corrupt, source + ": no pronunciations");
	return dict;
}

std::span<const Pronunciation> CmuDict::find(std::string_view word) const
{
	auto it = entries_.find(word);
	if (it == entries_.end())
		return {};
	return it->second;
}

} // namespace th
