#include "capture/take_list.h"

#include <nlohmann/json.hpp>

namespace th {

namespace {

constexpr uint64_t kMaxTakeListBytes = uint64_t{ 16 } << 20;

bool isSpace(char c)
{
	return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// Whether `text` is well-formed UTF-8, as nlohmann::json (which writes it into
// take.json) judges it; the take writer would otherwise replace the bad bytes.
bool isUtf8(const std::string &text)
{
	try {
		(void)nlohmann::json(text).dump();
		return true;
	} catch (const nlohmann::json::type_error &) {
		return false;
	}
}

} // namespace

std::string normaliseTranscript(const std::string &text)
{
	std::string out;
	bool space = false;
	for (char c : text) {
		if (isSpace(c)) {
			space = true;
			continue;
		}
		if (space && !out.empty())
			out += ' ';
		space = false;
		out += c;
	}
	return out;
}

Result<std::string> readTranscriptFile(const fs::path &path)
{
	Result<std::string> text = readFile(path, kMaxTranscriptBytes);
	if (!text)
		return text.error();
	if (!isUtf8(*text))
		return Error{ ErrorCode::InvalidArgument,
			      path.string() + ": the transcript is not UTF-8 text" };
	std::string normalised = normaliseTranscript(*text);
	if (normalised.empty())
		return Error{ ErrorCode::InvalidArgument,
			      path.string() + ": the transcript is empty" };
	return normalised;
}

Result<std::vector<TakeListEntry>> readTakeList(const fs::path &file)
{
	Result<std::string> text = readFile(file, kMaxTakeListBytes);
	if (!text)
		return text.error();
	std::vector<TakeListEntry> entries;
	size_t pos = 0;
	for (int line = 1; pos < text->size(); line++) {
		size_t end = text->find('\n', pos);
		if (end == std::string::npos)
			end = text->size();
		std::string row = text->substr(pos, end - pos);
		pos = end + 1;
		if (!row.empty() && row.back() == '\r')
			row.pop_back();
		if (row.find_first_not_of(" \t") == std::string::npos || row.front() == '#')
			continue;
		const std::string where = file.string() + ":" + std::to_string(line) + ": ";
		const size_t tab = row.find('\t');
		if (tab == std::string::npos || tab == 0)
			return Error{ ErrorCode::InvalidArgument,
				      where + "expected PATH<TAB>TRANSCRIPT" };
		TakeListEntry e;
		e.recording = row.substr(0, tab);
		if (e.recording.is_relative())
			e.recording = file.parent_path() / e.recording;
		if (!isUtf8(row))
			return Error{ ErrorCode::InvalidArgument,
				      where + "the line is not UTF-8 text" };
		e.transcript = normaliseTranscript(row.substr(tab + 1));
		e.line = line;
		if (e.transcript.empty())
			return Error{ ErrorCode::InvalidArgument,
				      where + "the transcript is empty" };
		if (Status s = checkInputFile(e.recording); !s)
			return Error{ s.error().code(), where + s.error().message() };
		entries.push_back(std::move(e));
	}
	if (entries.empty())
		return Error{ ErrorCode::InvalidArgument,
			      file.string() + ": no recordings listed" };
	return entries;
}

} // namespace th
