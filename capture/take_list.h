#pragma once

// What the corpus commands read besides the recordings: a transcript given as
// a file, a list of recordings with what is said in each (`corpus add
// --list`, one `PATH<TAB>TRANSCRIPT` a line), and the prompts a speaker reads
// while recording (`record --prompts`, one prompt a line).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"

namespace th {

// A transcript file larger than this is refused before it is read.
inline constexpr uint64_t kMaxTranscriptBytes = uint64_t{ 1 } << 20;

// The whitespace of a transcript (line breaks of a transcript file too) as
// single spaces, trimmed: take.json and transcript.txt hold one line.
std::string normaliseTranscript(const std::string &text);

// A transcript file, normalised; refused when it is not a regular file, is
// larger than kMaxTranscriptBytes, is not UTF-8 or holds nothing but space.
Result<std::string> readTranscriptFile(const fs::path &path);

// One line of a take list: the recording and what is said in it.
struct TakeListEntry {
	fs::path recording; // relative paths made relative to the list's folder
	std::string transcript;
	int line = 0;
};

// Lines of `PATH<TAB>TRANSCRIPT`; blank lines and lines starting with '#' are
// skipped. Every line is checked (the recording must be a regular file) before
// anything is imported, so a typo costs no half-done import. Errors name the
// list, the line and the fault.
Result<std::vector<TakeListEntry>> readTakeList(const fs::path &file);

// Bounds of a prompt list: a prompt is read in one take (a minute of speech
// is some 150 words), and a recording session is far below 10,000 takes.
inline constexpr uint64_t kMaxPromptListBytes = uint64_t{ 1 } << 20;
inline constexpr size_t kMaxPromptBytes = 1000;
inline constexpr size_t kMaxPrompts = 10000;

// One prompt: what the speaker is asked to say, and the take id to record it
// under (empty: the recorder numbers the takes).
struct Prompt {
	std::string id;
	std::string text; // normalised (normaliseTranscript)
	int line = 0;
};

// Lines of `TEXT` or `ID<TAB>TEXT`; blank lines and lines starting with '#'
// are skipped. Ids must be valid take ids (isValidTakeId) and unique. Errors
// name `source`, the line and the fault; a list of no prompts is refused.
Result<std::vector<Prompt>> parsePromptList(std::string_view text, const std::string &source);
// parsePromptList() of a file of at most kMaxPromptListBytes.
Result<std::vector<Prompt>> readPromptList(const fs::path &file);

} // namespace th
