#pragma once

// Finishing a take whose recording was cut off (the recorder killed, the
// machine reset, the disk full): what TakeWriter::flush last made durable in
// CORPUS/takes/.<id>.partial becomes a complete take. The recorder repairs on
// start; `talkinghead corpus repair` does it on demand.
//
// Kept: the frames that are whole both in video.avi and in frames.csv, and the
// audio up to the same time (cut to within a frame of the video's length, as
// take_rules.h asks). The partial folder is removed only once the repaired
// take is committed, so a failed repair loses nothing.

#include <cstdint>
#include <string>
#include <vector>

#include "capture/corpus.h"
#include "platform/error.h"

namespace th {

struct TakeRepair {
	std::string id;
	int64_t framesFound = 0;  // rows of frames.csv (whole lines)
	int64_t packetsFound = 0; // whole JPEG frames in video.avi
	int64_t framesKept = 0;
	int64_t audioFramesFound = 0; // sample frames in audio.wav
	int64_t audioFramesKept = 0;
	double seconds = 0; // length of the repaired take
	// The take was cut off before its first flush: nothing of it was durable
	// (frames.csv has no row), so its folder was removed and no take made.
	bool removed = false;
};

// The ids of the takes an interrupted write left in `corpus` (their partial
// folders), sorted.
std::vector<std::string> partialTakes(const Corpus &corpus);

// Takes committed but not listed in corpus.json, sorted: a writer killed
// between the rename that commits a take and the rewrite that lists it. Their
// folders are whole (take.json complete), so listing them finishes them.
std::vector<std::string> unlistedTakes(const Corpus &corpus);

// Repairs the partial take `id`. An error (no readable take.json, rows in
// frames.csv but not one whole frame) leaves the partial folder as it was.
Result<TakeRepair> repairPartialTake(Corpus &corpus, const std::string &id);

} // namespace th
