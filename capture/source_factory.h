#pragma once

// Opening frame and audio sources by URI:
//   file:<path>               a video file or an image folder (frames), a WAV file (audio)
//   <path>                    the same as file:<path>
//   take:<corpus dir>/<id>    a recorded take: video with its timestamps, audio on the same clock
//   v4l2:, libcamera:, alsa:  hardware capture (not in this build yet: Unsupported)

#include <memory>
#include <string>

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
	std::string scheme; // "file", "take", "v4l2", ... (lower case)
	std::string path;   // everything after "scheme:"
};

// Splits a URI; a string without a scheme (or naming an existing file) is a
// file path. Only syntax is checked here.
Result<SourceUri> parseSourceUri(const std::string &uri);

Result<std::unique_ptr<FrameSource>> openFrameSource(const std::string &uri,
                                                     const SourceOptions &options = {});
Result<std::unique_ptr<AudioSource>> openAudioSource(const std::string &uri,
                                                     const SourceOptions &options = {});

} // namespace th
