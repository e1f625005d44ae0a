#include "platform/pts.h"

#include <cmath>
#include <string>

#include "platform/landmarks_csv.h"
#include "platform/text_fields.h"

namespace th {

namespace {

constexpr uint64_t kMaxPtsBytes = uint64_t{ 16 } << 20;
constexpr int64_t kMaxPoints = 100'000;

Error corrupt(const fs::path &path, size_t line, const std::string &what)
{
	return { ErrorCode::Corrupt, path.string() + ":" + std::to_string(line) + ": " + what };
}

// "key: value" header line; false when the line has another shape.
bool headerField(std::string_view line, std::string_view key, std::string_view &value)
{
	line = trimSpaces(line);
	if (line.substr(0, key.size()) != key)
		return false;
	line.remove_prefix(key.size());
	line = trimSpaces(line);
	if (line.empty() || line.front() != ':')
		return false;
	value = trimSpaces(line.substr(1));
	return true;
}

} // namespace

Result<std::vector<double>> readPts(const fs::path &path)
{
	Result<std::string> text = readFile(path, kMaxPtsBytes);
	if (!text)
		return text.error();

	LineCursor cursor(*text);
	std::string_view line;
	std::string_view value;
	int64_t numPoints = -1;
	// Header lines before "{": version (optional, must be 1) and n_points (required).
	while (true) {
		if (!cursor.next(line))
			return corrupt(path, cursor.lineNumber(), "no \"{\" opening the points");
		std::string_view t = trimSpaces(line);
		if (t.empty())
			continue;
		if (t == "{")
			break;
		if (headerField(t, "version", value)) {
			int64_t v = 0;
			if (!parseInt64(value, v) || v != 1)
				return corrupt(path, cursor.lineNumber(),
				               "unsupported version \"" + std::string(value) +
				                       "\"");
		} else if (headerField(t, "n_points", value)) {
			if (!parseInt64(value, numPoints) || numPoints < 0 ||
			    numPoints > kMaxPoints)
				return corrupt(path, cursor.lineNumber(),
				               "n_points is not a count: \"" + std::string(value) +
				                       "\"");
		} else {
			return corrupt(path, cursor.lineNumber(),
			               "unexpected header line \"" + std::string(t) + "\"");
		}
	}
	if (numPoints < 0)
		return corrupt(path, cursor.lineNumber(), "no n_points before \"{\"");

	std::vector<double> xy;
	xy.reserve(static_cast<size_t>(numPoints) * 2);
	std::vector<std::string_view> fields;
	bool closed = false;
	while (cursor.next(line)) {
		std::string_view t = trimSpaces(line);
		if (t.empty())
			continue;
		if (t == "}") {
			closed = true;
			break;
		}
		splitWhitespace(t, fields);
		double x = 0;
		double y = 0;
		if (fields.size() != 2 || !parseDouble(fields[0], x) || !parseDouble(fields[1], y))
			return corrupt(path, cursor.lineNumber(),
			               "expected a point \"x y\", got \"" + std::string(t) + "\"");
		if (std::abs(x) > kMaxLandmarkCoordinate || std::abs(y) > kMaxLandmarkCoordinate)
			return corrupt(path, cursor.lineNumber(),
			               "the point \"" + std::string(t) +
			                       "\" is more than a million pixels out");
		if (static_cast<int64_t>(xy.size() / 2) == numPoints)
			return corrupt(path, cursor.lineNumber(),
			               "more points than n_points = " + std::to_string(numPoints));
		xy.push_back(x);
		xy.push_back(y);
	}
	if (!closed)
		return corrupt(path, cursor.lineNumber(), "no \"}\" closing the points");
	if (static_cast<int64_t>(xy.size() / 2) != numPoints)
		return corrupt(path, cursor.lineNumber(),
		               "n_points is " + std::to_string(numPoints) + " but " +
		                       std::to_string(xy.size() / 2) + " points are present");
	while (cursor.next(line))
		if (!trimSpaces(line).empty())
			return corrupt(path, cursor.lineNumber(), "text after the closing \"}\"");
	return xy;
}

Status writePts(const fs::path &path, std::span<const double> xy)
{
	if (xy.size() % 2 != 0)
		return Error{ ErrorCode::InvalidArgument, path.string() +
			                                          ": odd number of coordinates (" +
			                                          std::to_string(xy.size()) + ")" };
	for (double v : xy)
		if (!std::isfinite(v))
			return Error{ ErrorCode::InvalidArgument,
				      path.string() + ": coordinates must be finite" };
	std::string out = "version: 1\nn_points: " + std::to_string(xy.size() / 2) + "\n{\n";
	for (size_t i = 0; i < xy.size(); i += 2) {
		appendShortest(out, xy[i]);
		out += ' ';
		appendShortest(out, xy[i + 1]);
		out += '\n';
	}
	out += "}\n";
	return writeFileAtomic(path, out);
}

} // namespace th
