#pragma once

// What a corpus holds, for `talkinghead corpus info` and for a person planning
// more recording: its size, and its phone coverage (the codebook of Section 4
// can only blend contexts it has seen, so the diphones count as much as the
// phones).

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "capture/corpus.h"
#include "platform/error.h"

namespace th {

struct CorpusSummary {
	size_t takes = 0, incompleteTakes = 0;
	int64_t frames = 0;
	double seconds = 0;
	size_t labelledTakes = 0;             // with phones.lab
	size_t spokenPhones = 0;              // non-silence labels
	std::map<std::string, size_t> phones; // count of each phone
	size_t diphones = 0;                  // distinct pairs of adjacent phones, no pause between
};

// Reads every take's take.json and phones.lab (a take without labels is counted
// as not labelled). Errors: a take.json that cannot be read (naming it).
Result<CorpusSummary> summariseCorpus(const Corpus &corpus);

} // namespace th
