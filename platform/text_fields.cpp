#include "platform/text_fields.h"

#include <charconv>
#include <cmath>

namespace th {

std::string_view trimSpaces(std::string_view s)
{
	size_t b = 0;
	size_t e = s.size();
	while (b < e && (s[b] == ' ' || s[b] == '\t'))
		b++;
	while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t'))
		e--;
	return s.substr(b, e - b);
}

bool parseInt64(std::string_view field, int64_t &out)
{
	field = trimSpaces(field);
	if (field.empty())
		return false;
	const char *end = field.data() + field.size();
	auto [ptr, ec] = std::from_chars(field.data(), end, out);
	return ec == std::errc() && ptr == end;
}

bool parseDouble(std::string_view field, double &out)
{
	field = trimSpaces(field);
	if (field.empty())
		return false;
	const char *end = field.data() + field.size();
	auto [ptr, ec] = std::from_chars(field.data(), end, out);
	return ec == std::errc() && ptr == end && std::isfinite(out);
}

void appendInt(std::string &out, int64_t value)
{
	char buf[24];
	auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), value);
	out.append(buf, ptr);
}

void appendFixed(std::string &out, double value, int decimals)
{
	// 308 digits before the point at most, plus sign, point and decimals.
	char buf[400];
	auto [ptr, ec] =
	        std::to_chars(buf, buf + sizeof(buf), value, std::chars_format::fixed, decimals);
	if (ec != std::errc()) {
		out += "nan";
		return;
	}
	out.append(buf, ptr);
}

void appendShortest(std::string &out, double value)
{
	char buf[64];
	auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), value);
	if (ec != std::errc()) {
		out += "nan";
		return;
	}
	out.append(buf, ptr);
}

bool LineCursor::next(std::string_view &line)
{
	if (pos_ >= text_.size())
		return false;
	size_t nl = text_.find('\n', pos_);
	size_t end = nl == std::string_view::npos ? text_.size() : nl;
	line = text_.substr(pos_, end - pos_);
	if (!line.empty() && line.back() == '\r')
		line.remove_suffix(1);
	pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
	line_++;
	return true;
}

void splitFields(std::string_view line, char separator, std::vector<std::string_view> &fields)
{
	fields.clear();
	size_t start = 0;
	while (true) {
		size_t p = line.find(separator, start);
		if (p == std::string_view::npos) {
			fields.push_back(line.substr(start));
			return;
		}
		fields.push_back(line.substr(start, p - start));
		start = p + 1;
	}
}

void splitWhitespace(std::string_view line, std::vector<std::string_view> &fields)
{
	fields.clear();
	size_t i = 0;
	while (i < line.size()) {
		while (i < line.size() && (line[i] == ' ' || line[i] == '\t'))
			i++;
		size_t b = i;
		while (i < line.size() && line[i] != ' ' && line[i] != '\t')
			i++;
		if (i > b)
			fields.push_back(line.substr(b, i - b));
	}
}

} // namespace th
