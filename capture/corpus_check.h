#pragma once

// Verifies a corpus: corpus.json and every take, file by file. Each fault
// names the file it is about; the command line prints them and fails.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "platform/file.h"

namespace th {

struct CheckFault {
	fs::path file;
	std::string fault;
};

struct TakeInfo;

// What checkCorpus learns from the modules above capture, which own some of a
// take's files and their rules (ARCHITECTURE.md: capture knows neither).
struct CorpusCheckOptions {
	// Whether a label names a phone of the phone set (synth's); unset: not checked.
	std::function<bool(std::string_view)> knownPhone;
	// Checks of further files of a take (its tracking, say): each is called
	// for every registered take whose take.json reads, and adds its faults.
	using TakeCheck = std::function<void(const fs::path &takeDir, const TakeInfo &take,
	                                     std::vector<CheckFault> &faults)>;
	std::vector<TakeCheck> takeChecks;
};

// Checks, for every registered take: take.json parses, belongs to its folder
// and is complete; video.avi decodes (frames counted by decoding, not from the
// header) to frame_count frames of the corpus size; frames.csv and (if
// present) landmarks.csv have frame_count rows, and track.csv (if present)
// rows of frames of the take; audio.wav (when the corpus has audio) is 16-bit
// PCM in the corpus format and lasts frame_count / fps within one frame;
// phones.lab (if present) has labels, ordered, contiguous, inside the audio and
// (with options.knownPhone) of known phones; transcript.txt matches take.json;
// then options.takeChecks. Also reports take folders not in corpus.json and
// partial takes left by an interrupted write.
std::vector<CheckFault> checkCorpus(const fs::path &dir, const CorpusCheckOptions &options = {});

} // namespace th
