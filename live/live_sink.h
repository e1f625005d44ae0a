#pragma once

// What the live pipeline hands its outputs: one OutputFrame per rendered frame
// (the image the video sinks show, with the tracked face it was made from), and
// the captured audio for the sinks that want it. Each sink runs on a thread of
// its own (live/live_pipeline.h), so a slow or failing sink holds up no other.

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "capture/audio_source.h"
#include "live/blendshapes.h"
#include "platform/error.h"
#include "tracking/face_model.h"

namespace th {

// The tracked face of one frame, as the avatar shows it: after the optional
// smoothing and the easing to neutral while the face is lost.
struct TrackedFace {
	ShapeVector landmarks; // the fit, image pixels (the raw tracker output)
	FaceEncoding encoding; // pose, b_s, b_a
	BlendshapeWeights blendshapes;
	double confidence = 0; // the tracker's, 0..1
	bool found = false;    // the confidence reached the tracker's threshold
	double liveWeight = 1; // 1: the live face; 0: eased fully to neutral
};

struct OutputFrame {
	cv::Mat image; // BGR: the avatar, or the camera with the fit beside it
	TrackedFace face;
	int64_t index = 0;       // the source's frame index
	int64_t captureNs = 0;   // when the frame was captured (CLOCK_MONOTONIC)
	int64_t timestampNs = 0; // the source's own time stamp (for audio sync)
	double seconds = 0;      // the source time since its first frame
	int64_t renderedNs = 0;  // when rendering ended (CLOCK_MONOTONIC)
	double poseAngle = 0;    // the head's in-plane angle relative to the model's mean, radians
};

class LiveSink
{
public:
	virtual ~LiveSink();

	// How the user named it ("--out talk.mp4"): for the status and messages.
	virtual const std::string &name() const = 0;
	// One frame. An error stops this sink (reported; the others go on).
	virtual Status consume(const OutputFrame &frame) = 0;
	// Sinks that take the sound track say so; they then get every block.
	virtual bool wantsAudio() const { return false; }
	virtual Status consumeAudio(const AudioBlock &block)
	{
		(void)block;
		return {};
	}
	// The stream ended or the process stops: flush and close (an MP4 playable).
	virtual Status finish() { return {}; }
	// Passing faults the sink survived (a UDP receiver not listening yet).
	virtual uint64_t faults() const { return 0; }
};

} // namespace th
