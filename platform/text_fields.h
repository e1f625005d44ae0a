#pragma once

// Locale-independent number parsing and formatting for the text formats
// (CSV, .pts, HTK labels). std::from_chars/to_chars are used rather than
// strtod/printf because those follow the C locale (a "," decimal separator
// under de_DE would corrupt every file) and because to_chars gives the
// byte-identical output the writers promise.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace th {

// Whole-field parses: the entire (space-trimmed) field must be the number.
bool parseInt64(std::string_view field, int64_t &out);
// Rejects inf and nan: no format of ours stores them.
bool parseDouble(std::string_view field, double &out);

void appendInt(std::string &out, int64_t value);
// Fixed notation with `decimals` digits after the point ("%.4f" without the locale).
void appendFixed(std::string &out, double value, int decimals);
// The shortest text that reads back as exactly `value`.
void appendShortest(std::string &out, double value);

std::string_view trimSpaces(std::string_view s);

// Walks text line by line, accepting "\n" and "\r\n" endings; counts lines
// (1-based) for error messages.
class LineCursor
{
public:
	explicit LineCursor(std::string_view text) : text_(text) {}

	bool next(std::string_view &line);
	size_t lineNumber() const { return line_; }

private:
	std::string_view text_;
	size_t pos_ = 0;
	size_t line_ = 0;
};

// Split on `separator` into `fields` (cleared first; views into `line`).
void splitFields(std::string_view line, char separator, std::vector<std::string_view> &fields);
// Split on runs of spaces and tabs.
void splitWhitespace(std::string_view line, std::vector<std::string_view> &fields);

} // namespace th
