#include "platform/htk_label.h"

#include "platform/text_fields.h"

namespace th {

namespace {

constexpr uint64_t kMaxLabelFileBytes = uint64_t{ 64 } << 20;
// A label file covers one recording: a day of it is far past any. Times beyond
// are refused here, before a reader sizes frames or samples by them.
constexpr int64_t kMaxLabelTime = int64_t{ 24 } * 3600 * 10'000'000;

Error lineError(const std::string &source, size_t line, const std::string &what)
{
	return { ErrorCode::Corrupt, source + ":" + std::to_string(line) + ": " + what };
}

} // namespace

Result<std::vector<Label>> parseHtkLabels(std::string_view text, const std::string &source)
{
	std::vector<Label> labels;
	std::vector<std::string_view> fields;
	LineCursor cursor(text);
	std::string_view line;
	while (cursor.next(line)) {
		splitWhitespace(line, fields);
		if (fields.empty())
			continue;
		const size_t n = cursor.lineNumber();
		if (fields[0] == "#!MLF!#")
			return lineError(source, n, "a master label file (MLF), not a label file");
		if (fields[0] == "///")
			return lineError(source, n,
			                 "alternative label levels (\"///\") are not supported");
		// HTK allows "start end name [score] ..." ; we read the first three
		// fields and accept one numeric score (HVite -o output), nothing else,
		// so that a file in some other format is not half-understood.
		if (fields.size() < 3 || fields.size() > 4)
			return lineError(source, n,
			                 "expected \"start end name\", got " +
			                         std::to_string(fields.size()) + " fields");
		Label label;
		if (!parseInt64(fields[0], label.start) || !parseInt64(fields[1], label.end))
			return lineError(source, n,
			                 "start and end must be integers (100 ns units)");
		double score = 0;
		if (fields.size() == 4 && !parseDouble(fields[3], score))
			return lineError(source, n, "fourth field (score) is not a number");
		if (label.start < 0)
			return lineError(source, n, "negative start time");
		if (label.end > kMaxLabelTime)
			return lineError(source, n,
			                 "end time " + std::to_string(label.end) +
			                         " (100 ns units) is more than 24 hours in");
		if (label.end <= label.start)
			return lineError(source, n,
			                 "end time " + std::to_string(label.end) +
			                         " is not after start time " +
			                         std::to_string(label.start));
		if (!labels.empty() && label.start < labels.back().end)
			return lineError(source, n,
			                 "segment starts at " + std::to_string(label.start) +
			                         ", before the previous one ends (" +
			                         std::to_string(labels.back().end) + ")");
		label.name = std::string(fields[2]);
		labels.push_back(std::move(label));
	}
	return labels;
}

std::string formatHtkLabels(const std::vector<Label> &labels)
{
	std::string out;
	out.reserve(labels.size() * 24);
	for (const Label &l : labels) {
		appendInt(out, l.start);
		out += ' ';
		appendInt(out, l.end);
		out += ' ';
		out += l.name;
		out += '\n';
	}
	return out;
}

Result<std::vector<Label>> readHtkLabels(const fs::path &path)
{
	Result<std::string> text = readFile(path, kMaxLabelFileBytes);
	if (!text)
		return text.error();
	return parseHtkLabels(*text, path.string());
}

Status writeHtkLabels(const fs::path &path, const std::vector<Label> &labels)
{
	// Refuse to write what the reader would reject.
	for (size_t i = 0; i < labels.size(); i++) {
		const Label &l = labels[i];
		const std::string where = path.string() + ": label " + std::to_string(i) + ": ";
		if (l.start < 0 || l.end <= l.start)
			return Error{ ErrorCode::InvalidArgument,
				      where + "needs 0 <= start < end, got " +
				              std::to_string(l.start) + " " +
				              std::to_string(l.end) };
		if (i > 0 && l.start < labels[i - 1].end)
			return Error{ ErrorCode::InvalidArgument,
				      where + "overlaps the previous label" };
		if (l.name.empty() || l.name.find_first_of(" \t\r\n") != std::string::npos)
			return Error{ ErrorCode::InvalidArgument,
				      where + "name must be one non-empty word, got \"" + l.name +
				              "\"" };
	}
	return writeFileAtomic(path, formatHtkLabels(labels));
}

} // namespace th
