#include "platform/json_limits.h"

namespace th {

Status checkJsonDepth(std::string_view text, const std::string &what, int maxDepth)
{
	int depth = 0;
	bool inString = false;
	for (size_t i = 0; i < text.size(); i++) {
		const char c = text[i];
		if (inString) {
			if (c == '\\')
				i++; // the escaped character cannot end the string
			else if (c == '"')
				inString = false;
			continue;
		}
		if (c == '"') {
			inString = true;
		} else if (c == '[' || c == '{') {
			if (++depth > maxDepth)
				return Error{ ErrorCode::Corrupt,
					      what + ": JSON nested deeper than " +
					              std::to_string(maxDepth) + " levels" };
		} else if (c == ']' || c == '}') {
			if (depth > 0)
				depth--;
		}
	}
	return {};
}

} // namespace th
