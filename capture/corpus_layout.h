#pragma once

// The names of a corpus's files (docs/corpus-format.md), in one place:
//
//   DIR/corpus.json
//   DIR/takes/ID/take.json, video.avi, frames.csv, audio.wav, transcript.txt
//                phones.lab, words.lab, landmarks.csv, track.csv, track.params
//
// and the URI that opens a take as a source.

#include <array>
#include <string>

#include "platform/file.h"

namespace th {

namespace corpus_file {

inline constexpr const char *kCorpusJson = "corpus.json";
inline constexpr const char *kTakesDir = "takes";

// Written when a take is recorded or imported.
inline constexpr const char *kTakeJson = "take.json";
inline constexpr const char *kVideo = "video.avi";
inline constexpr const char *kFrames = "frames.csv";
inline constexpr const char *kAudio = "audio.wav";
inline constexpr const char *kTranscript = "transcript.txt";
// The fixture's exact landmarks; a recorded take has none.
inline constexpr const char *kLandmarks = "landmarks.csv";
// Written by align (phones.lab also by the fixture's synthesiser).
inline constexpr const char *kPhones = "phones.lab";
inline constexpr const char *kWords = "words.lab";
// Written by track --corpus.
inline constexpr const char *kTrack = "track.csv";
inline constexpr const char *kTrackParams = "track.params";

// The files a label set written by `align --labels NAME` must never replace.
inline constexpr std::array<const char *, 8> kNotLabels = { kVideo,    kAudio,      kFrames,
	                                                    kTakeJson, kTranscript, kLandmarks,
	                                                    kTrack,    kTrackParams };

} // namespace corpus_file

// "take:DIR/ID": the source URI of take `id` of the corpus in `corpusDir`.
inline std::string takeUri(const fs::path &corpusDir, const std::string &id)
{
	return "take:" + (corpusDir / id).string();
}

} // namespace th
