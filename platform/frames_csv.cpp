#include "platform/frames_csv.h"

#include <string>

#include "platform/text_fields.h"

namespace th {

namespace {

constexpr std::string_view kHeader = "frame,timestamp_ns";

Error corrupt(const fs::path &path, size_t line, const std::string &what)
{
	return { ErrorCode::Corrupt, path.string() + ":" + std::to_string(line) + ": " + what };
}

} // namespace

Result<std::vector<int64_t>> readFramesCsv(const fs::path &path)
{
	Result<std::string> text = readFile(path);
	if (!text)
		return text.error();
	return parseFramesCsv(*text, path);
}

Result<std::vector<int64_t>> parseFramesCsv(std::string_view text, const fs::path &path)
{
	LineCursor cursor(text);
	std::string_view line;
	if (!cursor.next(line) || trimSpaces(line) != kHeader)
		return corrupt(path, 1, "header must be \"frame,timestamp_ns\"");

	size_t lines = 0;
	for (char c : text)
		lines += c == '\n';
	std::vector<int64_t> ts;
	ts.reserve(lines);
	std::vector<std::string_view> fields;
	while (cursor.next(line)) {
		const size_t n = cursor.lineNumber();
		if (trimSpaces(line).empty()) {
			std::string_view rest;
			while (cursor.next(rest))
				if (!trimSpaces(rest).empty())
					return corrupt(path, n, "blank line inside the table");
			break;
		}
		splitFields(line, ',', fields);
		int64_t frame = 0;
		int64_t t = 0;
		if (fields.size() != 2 || !parseInt64(fields[0], frame) ||
		    !parseInt64(fields[1], t))
			return corrupt(path, n, "expected \"frame,timestamp_ns\" integers");
		if (frame != static_cast<int64_t>(ts.size()))
			return corrupt(path, n,
			               "frame " + std::to_string(frame) + " where frame " +
			                       std::to_string(ts.size()) + " was expected");
		if (!ts.empty() && t < ts.back())
			return corrupt(path, n,
			               "timestamp " + std::to_string(t) +
			                       " is before the previous (" +
			                       std::to_string(ts.back()) + ")");
		ts.push_back(t);
	}
	return ts;
}

Status writeFramesCsv(const fs::path &path, std::span<const int64_t> timestampsNs)
{
	std::string out(kHeader);
	out += '\n';
	out.reserve(out.size() + timestampsNs.size() * 24);
	for (size_t i = 0; i < timestampsNs.size(); i++) {
		if (i > 0 && timestampsNs[i] < timestampsNs[i - 1])
			return Error{ ErrorCode::InvalidArgument,
				      path.string() + ": timestamp of frame " + std::to_string(i) +
				              " goes backwards" };
		appendInt(out, static_cast<int64_t>(i));
		out += ',';
		appendInt(out, timestampsNs[i]);
		out += '\n';
	}
	return writeFileAtomic(path, out);
}

} // namespace th
