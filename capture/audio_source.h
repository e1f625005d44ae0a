#pragma once

// Where audio comes from: a sound card (ALSA: a later issue), a WAV file or a
// recorded take. Blocks carry the capture-clock time of their first sample, on
// the same clock as the frames of the matching FrameSource.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "platform/error.h"

namespace th {

struct AudioFormat {
	int sampleRate = 0;
	int channels = 0; // samples are S16, interleaved
};

struct AudioBlock {
	std::vector<int16_t> samples; // interleaved
	int64_t timestampNs = 0;      // capture-clock time of the first sample
	int64_t firstFrame = 0;       // sample-frame index of the first sample from the start

	size_t frames(int channels) const
	{
		return channels > 0 ? samples.size() / static_cast<size_t>(channels) : 0;
	}
};

class AudioSource
{
public:
	virtual ~AudioSource();

	virtual const AudioFormat &format() const = 0;

	// Blocks until audio is available; fills `block` with 1..maxFrames sample
	// frames (reusing its storage): true with audio, false at the end of the
	// stream, an Error on a fault.
	virtual Result<bool> read(AudioBlock &block, size_t maxFrames) = 0;

	virtual const std::string &uri() const = 0;
};

} // namespace th
