#pragma once

// Opening frame and audio sources by URI:
//   file:<path>               a video file or an image folder (frames), a WAV file (audio)
//   <path>                    the same as file:<path>
//   take:<corpus dir>/<id>    a recorded take: video with its timestamps, audio on the same clock
//   v4l2:, libcamera:, alsa:  hardware capture
// Device URIs choose their format with query parameters:
//   v4l2:/dev/video0?width=640&height=480&fps=30&format=MJPG
//   alsa:default?rate=48000&channels=1&period_ms=10

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "capture/audio_source.h"
#include "capture/frame_source.h"
#include "capture/pace_clock.h"

namespace th {

struct SourceOptions {
	// Deliver in real time (each item no earlier than its timestamp relative to
	// the first) instead of as fast as possible. Live sources ignore it.
	bool paced = false;
	// Shared between the frame and the audio source of one take to keep them in
	// step; null: each paced source gets its own.
	std::shared_ptr<PaceClock> paceClock;
};

struct SourceUri {
	std::string text;   // the URI as given, for messages
	std::string scheme; // "file", "take", "v4l2", ... (lower case)
	std::string path;   // after "scheme:" and before any "?"
	// "?key=value&..." of every scheme but file: (a file name may hold a "?").
	std::map<std::string, std::string> query;

	// Refuses a query key that is not in `known`, naming it and the known ones,
	// so that a misspelt parameter is not silently ignored.
	Status checkQueryKeys(const std::vector<std::string> &known) const;
	// A whole-number parameter within [min, max], or `fallback` when absent.
	Result<int64_t> queryInt(const std::string &key, int64_t fallback, int64_t min,
	                         int64_t max) const;
	// A finite number within [min, max], or `fallback` when absent.
	Result<double> queryNumber(const std::string &key, double fallback, double min,
	                           double max) const;
	std::string queryString(const std::string &key, const std::string &fallback) const;
};

// Splits a URI; a string without a scheme (or naming an existing file) is a
// file path. Only syntax is checked here.
Result<SourceUri> parseSourceUri(const std::string &uri);

// The schemes each kind of source is opened by, for messages and `devices`.
std::vector<std::string> frameSourceSchemes();
std::vector<std::string> audioSourceSchemes();

Result<std::unique_ptr<FrameSource>> openFrameSource(const std::string &uri,
                                                     const SourceOptions &options = {});
Result<std::unique_ptr<AudioSource>> openAudioSource(const std::string &uri,
                                                     const SourceOptions &options = {});

} // namespace th
