#pragma once

// Where audio comes from: a sound card (ALSA), a WAV file or a recorded take.
// Blocks carry the time of their first sample and say which clock that is on;
// a live source's clock is the same CLOCK_MONOTONIC as its frames'.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "platform/error.h"

namespace th {

// The clock an audio block's timestamp is on.
enum class AudioClock {
	Media,     // the file's or take's own time line (0 at its start, or as recorded)
	Monotonic, // this machine's CLOCK_MONOTONIC, as the device's frames are
};

struct AudioFormat {
	int sampleRate = 0;
	int channels = 0; // samples are S16, interleaved
};

struct AudioBlock {
	std::vector<int16_t> samples; // interleaved
	int64_t timestampNs = 0;      // time of the first sample, on `clock`
	// Sample-frame index of the first sample from the start of the stream. It
	// counts the frames a device lost (an overrun), so a gap shows as a jump
	// here rather than as audio silently shifted against the video.
	int64_t firstFrame = 0;
	// Frames lost just before this block (firstFrame jumped by this much).
	int64_t lostFrames = 0;
	AudioClock clock = AudioClock::Media;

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

	// As read(), but a wait that reaches `deadlineNs` (CLOCK_MONOTONIC) ends
	// with ErrorCode::Timeout. Sources that never wait for a device ignore it.
	virtual Result<bool> readUntil(AudioBlock &block, size_t maxFrames, int64_t deadlineNs)
	{
		(void)deadlineNs;
		return read(block, maxFrames);
	}

	// Ends a read blocked in another thread (or the next one) with
	// ErrorCode::Timeout; the source stays usable. Thread-safe.
	virtual void interrupt() {}

	virtual const std::string &uri() const = 0;
};

} // namespace th
