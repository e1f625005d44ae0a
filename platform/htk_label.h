#pragma once

// HTK label files: one "start end name" line per segment, times in 100 ns units
// (the HTK convention), as the paper's forced aligner wrote them.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"

namespace th {

struct Label {
	int64_t start = 0; // 100 ns units
	int64_t end = 0;   // 100 ns units, end > start
	std::string name;  // ARPAbet phone in lower case, "sil" for silence

	double startSeconds() const { return static_cast<double>(start) * 1e-7; }
	double endSeconds() const { return static_cast<double>(end) * 1e-7; }
};

constexpr int64_t kHtkUnitsPerSecond = 10'000'000;

// Parse label text; `source` names the file in error messages. Rejects
// malformed lines, end <= start, and segments that overlap or go backwards.
Result<std::vector<Label>> parseHtkLabels(std::string_view text, const std::string &source);
std::string formatHtkLabels(const std::vector<Label> &labels);

Result<std::vector<Label>> readHtkLabels(const fs::path &path);
Status writeHtkLabels(const fs::path &path, const std::vector<Label> &labels);

} // namespace th
