#pragma once

// Appending JSON values to a string whose capacity is reserved once: numbers by
// std::to_chars (shortest round-trip form; a non-finite number, which JSON cannot
// hold, as null), so that a line per frame costs no allocation once the string
// has grown to a frame's size.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace th::json_text {

inline void number(std::string &out, double v)
{
	if (!std::isfinite(v)) {
		out += "null";
		return;
	}
	char buf[32];
	const auto r = std::to_chars(buf, buf + sizeof(buf), v);
	out.append(buf, r.ptr);
}

inline void integer(std::string &out, int64_t v)
{
	char buf[24];
	const auto r = std::to_chars(buf, buf + sizeof(buf), v);
	out.append(buf, r.ptr);
}

// `"name":`, for names that need no escaping (ours are all identifiers).
inline void key(std::string &out, std::string_view name)
{
	out += '"';
	out += name;
	out += "\":";
}

// `"name":value` for a number; `,` before it unless it opens an object.
inline void field(std::string &out, std::string_view name, double v, bool first = false)
{
	if (!first)
		out += ',';
	key(out, name);
	number(out, v);
}

inline void intField(std::string &out, std::string_view name, int64_t v, bool first = false)
{
	if (!first)
		out += ',';
	key(out, name);
	integer(out, v);
}

inline void array(std::string &out, std::span<const double> values)
{
	out += '[';
	for (size_t i = 0; i < values.size(); ++i) {
		if (i)
			out += ',';
		number(out, values[i]);
	}
	out += ']';
}

} // namespace th::json_text
