#include "platform/landmarks_csv.h"

#include <cmath>
#include <string>

#include "platform/text_fields.h"

namespace th {

namespace {

// More points than any markup scheme uses: a bound that keeps a garbled header
// from making us allocate absurd rows.
constexpr int kMaxPoints = 100'000;
constexpr int kDecimals = 4;

std::string headerFor(int numPoints, bool withConfidence)
{
	std::string h = "frame";
	for (int i = 0; i < numPoints; i++) {
		h += ",x" + std::to_string(i);
		h += ",y" + std::to_string(i);
	}
	if (withConfidence)
		h += ",confidence";
	return h;
}

Error corrupt(const fs::path &path, size_t line, const std::string &what)
{
	return { ErrorCode::Corrupt, path.string() + ":" + std::to_string(line) + ": " + what };
}

} // namespace

Result<LandmarkTable> readLandmarksCsv(const fs::path &path)
{
	Result<std::string> text = readFile(path);
	if (!text)
		return text.error();

	LineCursor cursor(*text);
	std::string_view line;
	if (!cursor.next(line))
		return Error{ ErrorCode::Corrupt, path.string() + ": empty file, no header row" };

	// Header: its column count fixes numPoints and whether confidence is present;
	// then it must read exactly like the header we would write.
	std::vector<std::string_view> fields;
	splitFields(line, ',', fields);
	const bool withConfidence = trimSpaces(fields.back()) == "confidence";
	const size_t pointColumns = fields.size() - 1 - (withConfidence ? 1 : 0);
	if (fields.size() < 3 || pointColumns % 2 != 0 ||
	    pointColumns / 2 > static_cast<size_t>(kMaxPoints))
		return corrupt(path, 1, "header must be \"frame,x0,y0,...[,confidence]\"");
	const int numPoints = static_cast<int>(pointColumns / 2);
	{
		std::string expected = headerFor(numPoints, withConfidence);
		std::string got;
		for (size_t i = 0; i < fields.size(); i++) {
			if (i)
				got += ',';
			got += trimSpaces(fields[i]);
		}
		if (got != expected)
			return corrupt(path, 1,
			               "header does not name the columns frame,x0,y0,... in order");
	}

	LandmarkTable table;
	table.numPoints = numPoints;
	// Rows can be counted before parsing: reserve once (bounded by the file size).
	size_t lines = 0;
	for (char c : *text)
		lines += c == '\n';
	table.frame.reserve(lines);
	table.xy.reserve(lines * pointColumns);
	if (withConfidence)
		table.confidence.reserve(lines);

	while (cursor.next(line)) {
		const size_t n = cursor.lineNumber();
		if (trimSpaces(line).empty()) {
			// Only trailing blank lines are tolerated.
			std::string_view rest;
			while (cursor.next(rest))
				if (!trimSpaces(rest).empty())
					return corrupt(path, n, "blank line inside the table");
			break;
		}
		splitFields(line, ',', fields);
		if (fields.size() != pointColumns + 1 + (withConfidence ? 1 : 0))
			return corrupt(path, n,
			               "expected " +
			                       std::to_string(pointColumns + 1 +
			                                      (withConfidence ? 1 : 0)) +
			                       " columns, got " + std::to_string(fields.size()));
		int64_t frame = 0;
		if (!parseInt64(fields[0], frame) || frame < 0)
			return corrupt(path, n, "frame index is not a non-negative integer");
		if (!table.frame.empty() && frame <= table.frame.back())
			return corrupt(path, n,
			               "frame " + std::to_string(frame) +
			                       " does not follow frame " +
			                       std::to_string(table.frame.back()));
		table.frame.push_back(frame);
		for (size_t c = 0; c < pointColumns; c++) {
			double v = 0;
			if (!parseDouble(fields[1 + c], v))
				return corrupt(path, n,
				               "column " + std::to_string(c + 2) +
				                       " is not a finite number");
			if (std::abs(v) > kMaxLandmarkCoordinate)
				return corrupt(path, n,
				               "column " + std::to_string(c + 2) + " (" +
				                       std::string(fields[1 + c]) +
				                       ") is more than a million pixels out");
			table.xy.push_back(v);
		}
		if (withConfidence) {
			double v = 0;
			if (!parseDouble(fields.back(), v))
				return corrupt(path, n, "confidence is not a finite number");
			table.confidence.push_back(v);
		}
	}
	return table;
}

Status writeLandmarksCsv(const fs::path &path, const LandmarkTable &table)
{
	const std::string where = path.string() + ": ";
	if (table.numPoints < 1 || table.numPoints > kMaxPoints)
		return Error{ ErrorCode::InvalidArgument,
			      where + "number of points out of range: " +
			              std::to_string(table.numPoints) };
	const size_t cols = 2 * static_cast<size_t>(table.numPoints);
	if (table.xy.size() != table.rows() * cols)
		return Error{ ErrorCode::InvalidArgument,
			      where + "xy holds " + std::to_string(table.xy.size()) +
			              " values, expected rows x 2 x points = " +
			              std::to_string(table.rows() * cols) };
	if (!table.confidence.empty() && table.confidence.size() != table.rows())
		return Error{ ErrorCode::InvalidArgument,
			      where + "confidence must be empty or have one value per row" };
	for (size_t r = 0; r < table.rows(); r++) {
		if (table.frame[r] < 0 || (r > 0 && table.frame[r] <= table.frame[r - 1]))
			return Error{
				ErrorCode::InvalidArgument,
				where + "frame indices must be non-negative and increasing (row " +
				        std::to_string(r) + ")"
			};
	}
	for (double v : table.xy)
		if (!std::isfinite(v))
			return Error{ ErrorCode::InvalidArgument,
				      where + "coordinates must be finite" };
	for (double v : table.confidence)
		if (!std::isfinite(v))
			return Error{ ErrorCode::InvalidArgument,
				      where + "confidences must be finite" };

	const bool withConfidence = !table.confidence.empty();
	std::string out = headerFor(table.numPoints, withConfidence);
	out += '\n';
	out.reserve(out.size() + table.rows() * (8 + cols * 10));
	for (size_t r = 0; r < table.rows(); r++) {
		appendInt(out, table.frame[r]);
		const double *p = table.row(r);
		for (size_t c = 0; c < cols; c++) {
			out += ',';
			appendFixed(out, p[c], kDecimals);
		}
		if (withConfidence) {
			out += ',';
			appendFixed(out, table.confidence[r], kDecimals);
		}
		out += '\n';
	}
	return writeFileAtomic(path, out);
}

} // namespace th
