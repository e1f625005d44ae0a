#pragma once

// One capture, two consumers: the recorder keeps every frame and sample for
// the corpus, and the live process (live/) tracks and shows them. A camera or a
// microphone can be opened once only, so the recorder's capture threads hand
// what they capture to a CaptureTee (TakeRecorder::setMonitor), which serves it
// again as a FrameSource and an AudioSource of its own.
//
// The recorder never waits for the second consumer: a consumer that falls
// behind sees the newest frame (the frames it missed are counted), and audio
// it did not take in time is counted as an overrun of that length, as a sound
// card's, so its sound track stays in place. With TeeOptions::lossless the
// recorder waits instead (a replayed file processed in full).
//
// Frames are copied into buffers the tee allocates at the first frame and
// reuses: a device buffer goes back to the driver as soon as the recorder has
// its bytes, whatever the second consumer holds.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "capture/audio_source.h"
#include "capture/frame_source.h"
#include "platform/error.h"

namespace th {

// What a capture thread shows a second consumer. Called on the recorder's
// video and audio threads; an implementation must not block them for long.
class CaptureMonitor
{
public:
	virtual ~CaptureMonitor();
	// A frame as the source grabbed it (MJPEG as delivered), or as it read it.
	virtual void frameGrabbed(const CapturedFrame &frame) = 0;
	virtual void frameRead(const Frame &frame) = 0;
	virtual void videoLost() = 0;
	virtual void videoReopened() = 0;
	// The video ended: at the end of a replayed source, or with the fault that
	// ended it (null: the end of the stream, or the recorder stopped).
	virtual void videoEnded(const Error *fault) = 0;
	virtual void audioRead(const AudioBlock &block) = 0;
	virtual void audioEnded(const Error *fault) = 0;
};

struct TeeOptions {
	// Frames held for the consumer, newest first; the oldest is dropped for
	// a new one when the consumer has not taken it.
	size_t frames = 2;
	// Audio held for the consumer, in blocks (two seconds of 10 ms blocks).
	size_t audioBlocks = 200;
	// Wait for the consumer rather than drop (replayed sources only: a
	// camera would drop frames while the recorder waits).
	bool lossless = false;
};

class CaptureTee : public CaptureMonitor
{
public:
	// The formats and URIs are the recorder's sources'; `grabs` is whether the
	// video source grabs (its frames then reach the consumer undecoded).
	// `audio` with a sample rate of 0: no audio.
	CaptureTee(const FrameFormat &video, std::string videoUri, bool grabs,
	           const AudioFormat &audio, std::string audioUri, const TeeOptions &options = {});
	~CaptureTee() override;
	CaptureTee(const CaptureTee &) = delete;
	CaptureTee &operator=(const CaptureTee &) = delete;

	// The consumer's sources. Each may be taken once; they keep the tee alive.
	static std::unique_ptr<FrameSource> frameSource(const std::shared_ptr<CaptureTee> &tee);
	static std::unique_ptr<AudioSource> audioSource(const std::shared_ptr<CaptureTee> &tee);

	// Frames the consumer never took, and audio sample frames it lost.
	uint64_t droppedFrames() const;
	int64_t lostAudioFrames() const;
	// The consumer is gone or stopping: nothing waits for it any more, and
	// what the recorder captures from now on is not kept for it.
	void close();

	void frameGrabbed(const CapturedFrame &frame) override;
	void frameRead(const Frame &frame) override;
	void videoLost() override;
	void videoReopened() override;
	void videoEnded(const Error *fault) override;
	void audioRead(const AudioBlock &block) override;
	void audioEnded(const Error *fault) override;

	struct VideoSlot;
	class TeeFrameSource;
	class TeeAudioSource;

private:
	// Under mutex_: a free slot for the next frame, or the oldest pending one
	// (dropped); null when the consumer holds every slot (lossless: after a wait).
	VideoSlot *slotForFrame(std::unique_lock<std::mutex> &lock);
	void publish(VideoSlot *slot, std::unique_lock<std::mutex> &lock);
	void release(VideoSlot *slot);

	const FrameFormat videoFormat_;
	const std::string videoUri_;
	const bool grabs_;
	const AudioFormat audioFormat_;
	const std::string audioUri_;
	const TeeOptions options_;

	mutable std::mutex mutex_;
	std::condition_variable videoReady_, videoRoom_, audioReady_, audioRoom_;
	// The frame slots: free, pending (oldest first), or held by the consumer.
	std::vector<std::unique_ptr<VideoSlot>> slots_;
	std::vector<VideoSlot *> free_;
	std::deque<VideoSlot *> pending_;
	uint64_t droppedFrames_ = 0;
	bool lost_ = false;       // the camera is lost (reported once to the consumer)
	bool lostSeen_ = false;   // the consumer was told
	bool videoEnded_ = false; // no more frames
	std::optional<Error> videoFault_;
	bool videoInterrupted_ = false;
	bool closed_ = false;

	std::vector<AudioBlock> audioPool_;
	std::vector<size_t> audioFree_;
	std::deque<size_t> audioPending_;
	size_t audioOffset_ = 0; // sample frames of the front block already read
	int64_t audioLost_ = 0;  // lost before the next block the consumer reads
	int64_t audioLostTotal_ = 0;
	bool audioEnded_ = false;
	std::optional<Error> audioFault_;
	bool audioInterrupted_ = false;
};

} // namespace th
