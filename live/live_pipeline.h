#pragma once

// The live process (`talkinghead live`): camera frames and audio in, the
// tracked face retargeted onto the avatar (Section 5.1) out, to any number of
// sinks. Every stage has a thread of its own:
//
//   capture -> [decode] -> track -> render -> sink, sink, ...
//   audio   ---------------------------------> the sinks that want audio
//
// Video passes through bounded newest-wins queues: a stage that falls behind
// sees the newest frame, and every frame it never saw is counted. Audio passes
// through lossless queues: the audio thread waits rather than lose a sample.
// Frames live in slot pools made at start (live/slot_pool.h), so in steady state
// passing a frame allocates nothing; a sink gets a reference, never a copy.
//
// The decode stage exists for sources that grab (V4L2): their compressed frames
// are decoded on its thread. File and take sources decode inside read(), on the
// capture thread.
//
// Every frame that reaches the tracker is fitted. Re-initialisation from the
// face detector runs on a side thread (tracking/async_face_detector.h), so a
// lost face never stalls the frame loop.
//
// Faults: the source ending finishes every sink (their outputs final); a lost
// camera is reopened, with the avatar holding its last frame meanwhile and the
// state saying so; a sink that fails is reported and dropped while the others go
// on; stop() (SIGINT, SIGTERM) ends the capture and finishes every sink.

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "capture/audio_source.h"
#include "capture/frame_source.h"
#include "live/face_driver.h"
#include "live/face_easing.h"
#include "live/live_sink.h"
#include "live/live_stats.h"
#include "live/one_euro_filter.h"
#include "platform/error.h"
#include "render/avatar_video.h"
#include "tracking/face_detector.h"
#include "tracking/face_model.h"
#include "tracking/face_tracker.h"

namespace th {

enum class LiveLayout {
	Avatar,     // the avatar alone
	SideBySide, // the camera with the fitted mesh, then the avatar
};

struct LiveOptions {
	TrackerOptions tracker;
	AvatarVideoOptions avatar;
	LiveLayout layout = LiveLayout::Avatar;
	// One Euro smoothing of the pose and of b_s (off by default: it costs
	// latency, see docs/live.md).
	bool smooth = false;
	OneEuroParams poseFilter{ .minCutoff = 1.0, .beta = 0.5 };
	OneEuroParams shapeFilter{ .minCutoff = 1.5, .beta = 0.5 };
	FaceEasingOptions easing;
	// Newest-wins video queues (a live camera). False: every queue is
	// lossless and a stage waits for the next, so every frame reaches every
	// sink (a file processed in full; the source should then not be paced).
	bool dropFrames = true;
	// Queue lengths: between the video stages, in front of each sink, and of
	// audio blocks in front of each audio sink.
	size_t stageQueue = 2;
	size_t sinkQueue = 4;
	size_t audioQueue = 512;
	// Audio is read in blocks of this many milliseconds.
	int audioBlockMs = 10;
	// A lost camera is retried for this long at a time, until stop().
	int reopenTimeoutMs = 1000;
};

// What the status shows besides the counters.
enum class LiveState {
	Starting,
	Running,
	SourceLost, // the camera was lost; reopening
	Ended,      // the source ended; the sinks are finishing
	Stopping,   // stop() was called
	Failed,     // the source failed for good
};
const char *liveStateName(LiveState state);

struct SinkReport {
	std::string name;
	uint64_t frames = 0;  // frames the sink consumed
	uint64_t dropped = 0; // frames its queue dropped
	uint64_t faults = 0;  // passing faults it survived
	bool failed = false;
	std::string error; // the first error, when failed
};

struct StageTimes {
	LatencyPercentiles decode, track, render;
};

// What the tracker made of one frame, before any smoothing or easing: the raw
// fit and its encoding in face space (Section 4), as `track` would store it.
struct TrackedSample {
	int64_t timestampNs = 0; // the source's time stamp of the frame
	int64_t index = 0;       // the source's frame index
	double confidence = 0;
	bool found = false;
	const ShapeVector *landmarks = nullptr; // image pixels
	const FaceEncoding *encoding = nullptr; // pose, b_s, b_a
};

// Told of every frame the tracker fitted, on the track thread: it must copy
// what it keeps and return quickly.
class TrackListener
{
public:
	virtual ~TrackListener();
	virtual void tracked(const TrackedSample &sample) = 0;
};

class LivePipeline
{
public:
	// Borrows `model` (it must outlive the pipeline). `audio` may be null.
	// `makeDetector` builds the face detector once, on the detector's thread
	// (may be null: re-initialisation then uses the model's mean pose only).
	static Result<std::unique_ptr<LivePipeline>>
	create(const FaceModel &model, std::unique_ptr<FrameSource> video,
	       std::unique_ptr<AudioSource> audio, std::vector<std::unique_ptr<LiveSink>> sinks,
	       const LiveOptions &options,
	       std::function<std::unique_ptr<FaceDetector>()> makeDetector = {});
	// The avatar driven by `driver` (speech, text) instead of a camera: the
	// driver's faces take the place of the capture and track stages, under
	// the model's mean pose; it hears `audio` (required) before the sinks.
	// The layout must be the avatar alone. The pipeline ends when the driver
	// has given its last face after the audio ended (or stop()).
	static Result<std::unique_ptr<LivePipeline>>
	createDriven(const FaceModel &model, std::unique_ptr<FaceDriver> driver,
	             std::unique_ptr<AudioSource> audio,
	             std::vector<std::unique_ptr<LiveSink>> sinks, const LiveOptions &options);
	// Stops (as stop()) and joins every thread.
	~LivePipeline();
	LivePipeline(const LivePipeline &) = delete;
	LivePipeline &operator=(const LivePipeline &) = delete;

	// Borrows `listener` (it must outlive the pipeline); set before start().
	void setTrackListener(TrackListener *listener);

	// Starts every thread and waits until the avatar's renderer is ready; an
	// error (no EGL, a bad avatar) leaves nothing running.
	Status start();
	// Ends the capture; the frames already captured still reach the sinks,
	// which then finish. Safe from any thread, and more than once.
	void stop();
	// True once every stage has ended (the source ended or stop()).
	bool done() const;
	// Waits for the end. An error when the source failed for good; sink faults
	// are in sinks().
	Status wait();

	LiveState state() const;
	LiveStats &stats();
	std::vector<SinkReport> sinks() const;
	StageTimes stageTimes();
	// Frames a newest-wins queue or a full pool dropped, all stages.
	uint64_t dropped() const;
	// Frames the source delivered that did not decode (counted, skipped).
	uint64_t corrupt() const;
	// The avatar's renderer ("llvmpipe (LLVM ...)"), once started.
	std::string glRenderer() const;
	// The size of the sinks' frames, once started.
	cv::Size outputSize() const;
	// The size of the frames the sinks get for `options` and a source of
	// `format`: the avatar's, plus the camera scaled to its height when side
	// by side (even, for 4:2:0 video).
	static cv::Size outputSizeFor(const LiveOptions &options, const FrameFormat &format);

	struct Impl;

private:
	explicit LivePipeline(std::unique_ptr<Impl> impl);
	static Result<std::unique_ptr<LivePipeline>>
	make(const FaceModel &model, std::unique_ptr<FrameSource> video,
	     std::unique_ptr<FaceDriver> driver, std::unique_ptr<AudioSource> audio,
	     std::vector<std::unique_ptr<LiveSink>> sinks, const LiveOptions &options,
	     std::function<std::unique_ptr<FaceDetector>()> makeDetector);

	std::unique_ptr<Impl> impl_;
};

} // namespace th
