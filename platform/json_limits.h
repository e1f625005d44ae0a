#pragma once

// Bounds on JSON that comes from outside, checked on the text before parsing.
// nlohmann-json parses without recursion, but copying, comparing and dumping a
// value recurse once per level, so a file nested 100,000 deep would overflow
// the stack long after the parse succeeded.

#include <string>
#include <string_view>

#include "platform/error.h"

namespace th {

// Deep enough for every format the project reads (glTF's deepest is under 10).
constexpr int kMaxJsonDepth = 64;

// Refuses `text` when its arrays and objects nest deeper than `maxDepth`;
// `what` names the file or field in the message. Brackets inside strings do
// not count. Only nesting is checked: the parser still judges the syntax.
Status checkJsonDepth(std::string_view text, const std::string &what, int maxDepth = kMaxJsonDepth);

} // namespace th
