#pragma once

// The outputs a user asks the live process for (`talkinghead live --out
// --frames --json --vmc --v4l2-out --preview`), opened as the pipeline's sinks,
// in that order; an empty target is left out.

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "capture/audio_source.h"
#include "live/live_sink.h"
#include "platform/error.h"

namespace th {

struct LiveOutputs {
	std::string mp4;      // an MP4 file with the captured sound
	std::string frames;   // a folder of PNG frames
	std::string json;     // "-" (stdout), a socket, a named pipe or a file: a JSON line a frame
	std::string vmc;      // HOST:PORT of a VMC receiver (VSeeFace, VTube Studio, ...)
	std::string v4l2Out;  // a v4l2loopback device: a virtual webcam
	bool preview = false; // a window on the desktop (DISPLAY)
	std::string play;     // alsa:PCM: the sound played (the text drive's voice)
};

// Every output of `outputs` at the output frame `size` and `fps`, with `audio`
// the captured sound's format (sampleRate 0: none). Errors are the first
// sink's that cannot be opened (naming its file, folder, socket or device).
Result<std::vector<std::unique_ptr<LiveSink>>>
openLiveOutputs(const LiveOutputs &outputs, cv::Size size, double fps, const AudioFormat &audio);

} // namespace th
