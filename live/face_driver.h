#pragma once

// What drives the avatar when no camera does: a source of faces in face space
// (b_s, b_a), paced by the audio the live pipeline reads. The pipeline hands
// the driver every audio block before its sinks get it, takes faces from it
// in place of the capture and tracking stages, and renders them as it renders
// tracked ones (live/live_pipeline.h). The speech driver
// (live/speech_driver.h) is one: the avatar speaks what the microphone hears.

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "capture/audio_source.h"
#include "platform/error.h"

namespace th {

// One driven frame: its parameters and where it sits in time.
struct DrivenFace {
	Eigen::VectorXd bs, ba; // sized by the driver's model
	int64_t index = 0;      // frame f of the stream
	double seconds = 0;     // f / fps: its time from the audio's first sample
	// The audio clock's time stamp of that instant (the audio's own clock, so
	// that a sink lays the sound beside it: lips and sound in step).
	int64_t timestampNs = 0;
	// CLOCK_MONOTONIC when the audio of that instant was captured (a device's
	// own time, or when a replay released it): latency counts from here.
	int64_t captureNs = 0;
};

class FaceDriver
{
public:
	virtual ~FaceDriver();

	// For messages and the status line ("speech: phone recogniser, lag 250 ms").
	virtual std::string describe() const = 0;
	// Before the first audio block, on the thread that starts the pipeline.
	virtual Status start(const AudioFormat &format) = 0;
	// Every audio block, in order, on the pipeline's audio thread: copy what
	// is kept, return at once.
	virtual void audio(const AudioBlock &block) = 0;
	// No more audio (the source ended, failed or was stopped).
	virtual void audioEnded() = 0;
	// The next face, waiting up to `timeoutMs`. True with `out` filled; false
	// once every face is out after audioEnded(); Timeout when none came in
	// time; another error when the driver failed for good.
	virtual Result<bool> next(DrivenFace &out, int timeoutMs) = 0;
	// Wakes a waiting next() and ends the driver's work (stop()).
	virtual void interrupt() = 0;
	// Frames the driver had to drop because nobody took them in time.
	virtual uint64_t dropped() const { return 0; }
};

} // namespace th
