#pragma once

// Verifies a corpus: corpus.json and every take, file by file. Each fault
// names the file it is about; the command line prints them and fails.

#include <string>
#include <vector>

#include "platform/file.h"

namespace th {

struct CheckFault {
	fs::path file;
	std::string fault;
};

// Checks, for every registered take: take.json parses, belongs to its folder
// and is complete; video.avi decodes (frames counted by decoding, not from the
// header) to frame_count frames of the corpus size; frames.csv and (if
// present) landmarks.csv have frame_count rows; audio.wav (when the corpus has
// audio) has the corpus format and lasts frame_count / fps within one frame;
// phones.lab (if present) is ordered, contiguous and inside the audio;
// transcript.txt matches take.json. Also reports take folders not in
// corpus.json and partial takes left by an interrupted write.
std::vector<CheckFault> checkCorpus(const fs::path &dir);

} // namespace th
