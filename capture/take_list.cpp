#include "capture/take_list.h"

#include <unordered_set>

#include <nlohmann/json.hpp>

#include "capture/corpus.h"
#include "platform/text_fields.h"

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

Result<std::vector<Prompt>> parsePromptList(std::string_view text, const std::string &source)
{
	std::vector<Prompt> prompts;
	std::unordered_set<std::string> ids;
	LineCursor cursor(text);
	for (std::string_view row; cursor.next(row);) {
		if (row.find_first_not_of(" \t\r\v\f") == std::string_view::npos ||
		    row.front() == '#')
			continue;
		const std::string where = source + ":" + std::to_string(cursor.lineNumber()) + ": ";
		if (prompts.size() == kMaxPrompts)
			return Error{ ErrorCode::InvalidArgument,
				      where + "more than " + std::to_string(kMaxPrompts) +
				              " prompts" };
		const std::string line(row);
		if (!isUtf8(line))
			return Error{ ErrorCode::InvalidArgument,
				      where + "the line is not UTF-8 text" };
		Prompt p;
		p.line = static_cast<int>(cursor.lineNumber());
		const size_t tab = line.find('\t');
		std::string said = line;
		if (tab != std::string::npos) {
			p.id = std::string(trimSpaces(std::string_view(line).substr(0, tab)));
			said = line.substr(tab + 1);
			if (!isValidTakeId(p.id))
				return Error{
					ErrorCode::InvalidArgument,
					where + "\"" + p.id.substr(0, 80) +
					        "\" is not a take id (1-64 of A-Z a-z 0-9 _ - .)"
				};
			if (!ids.insert(p.id).second)
				return Error{ ErrorCode::InvalidArgument,
					      where + "take " + p.id + " is prompted twice" };
		}
		p.text = normaliseTranscript(said);
		if (p.text.empty())
			return Error{ ErrorCode::InvalidArgument, where + "the prompt is empty" };
		if (p.text.size() > kMaxPromptBytes)
			return Error{ ErrorCode::InvalidArgument,
				      where + "the prompt is longer than " +
				              std::to_string(kMaxPromptBytes) +
				              " bytes: more than one take can hold" };
		prompts.push_back(std::move(p));
	}
	if (prompts.empty())
		return Error{ ErrorCode::InvalidArgument, source + ": no prompts" };
	return prompts;
}

Result<std::vector<Prompt>> readPromptList(const fs::path &file)
{
	Result<std::string> text = readFile(file, kMaxPromptListBytes);
	if (!text)
		return text.error();
	return parsePromptList(*text, file.string());
}

} // namespace th
