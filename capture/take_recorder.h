#pragma once

// Recording takes from a camera and a microphone (or replayed sources) into a
// corpus, as `talkinghead record` does. Three threads:
//
//   video: grab (or read), the bytes as delivered --+
//   audio: read blocks ------------------------------+--> writer -> TakeWriter
//
// Capture runs from start() to stop(), between takes too, so that the frame
// rate, the drops and the audio level can be watched before a take starts.
// The writer owns the take: a take starts at the first frame after
// beginTake(), and its audio at that frame's time (the last second of audio is
// kept for that); it ends after the last frame before endTake(), with the
// audio cut at the end of that frame. MJPEG is stored as delivered, never
// re-encoded.
//
// Nothing captured is dropped on the way to the disk: the queue to the writer
// is lossless, bounded only by memory (RecorderOptions::maxQueuedBytes), so
// that a slow disk never makes the camera wait and drop frames. The take is
// flushed (TakeWriter::flush) every flushIntervalMs: a kill loses at most that,
// plus the queue, and take_repair.h finishes the take on the next start.
// A full disk ends the take with what fit; a lost camera is reopened and the
// gap shows in the frame times; an audio overrun is written as silence of the
// lost length, so that the audio never shifts against the video.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "capture/audio_source.h"
#include "capture/capture_tee.h"
#include "capture/corpus.h"
#include "capture/frame_source.h"
#include "capture/speech_detector.h"
#include "platform/error.h"

namespace th {

struct RecorderOptions {
	int audioBlockMs = 10;
	// How much of a take a kill can lose (plus what is queued).
	int flushIntervalMs = 250;
	// Beyond this much queued for the writer the disk cannot keep up: the
	// take ends with what was written (what is queued is still written).
	size_t maxQueuedBytes = size_t{ 256 } << 20;
	// A lost camera is retried for this long at a time, until stop().
	int reopenTimeoutMs = 1000;
	// How long endTake waits for the audio to reach the end of the last frame
	// before it ends the take with the audio it has.
	int audioWaitMs = 1000;
	int jpegQuality = TakeWriter::kDefaultJpegQuality; // raw (YUYV, NV12) frames only
	// Frames kept while no take runs, so that a take can start before it was
	// asked for (beginTake's startAtNs: a take started by speech).
	int preRollMs = 1000;
	// The speech detector on the audio (RecorderStats::speaking).
	SpeechDetectorOptions speech;
};

enum class RecorderState {
	Idle,      // capturing, no take
	Armed,     // beginTake(): the next frame starts the take
	Recording, // frames and audio go to the take
	Finishing, // endTake(): the audio is catching up with the last frame
};
const char *recorderStateName(RecorderState state);

struct RecorderStats {
	RecorderState state = RecorderState::Idle;
	// Video, since start().
	uint64_t frames = 0;
	double fps = 0; // over the last second of frame times
	// Frames missing from the device's sequence: those it dropped, and the
	// corrupt ones skipped.
	uint64_t dropped = 0;
	uint64_t corrupt = 0;    // buffers the device flagged, skipped
	uint64_t deviceLost = 0; // times the camera was lost
	bool sourceLost = false; // the camera is lost now (being reopened)
	bool videoEnded = false; // a replayed source reached its end
	// Audio, since start().
	double levelDb = -120; // peak of the last 100 ms, dB full scale
	uint64_t clipped = 0;  // samples at full scale
	uint64_t overruns = 0; // audio overruns (each written as silence)
	int64_t lostAudioFrames = 0;
	bool audioEnded = false;
	// The speech detector (speech_detector.h): whether someone speaks, where
	// the speech began, and where the silence after it began (0: none yet).
	bool speaking = false;
	int64_t speechStartNs = 0;
	int64_t silenceStartNs = 0;
	// The take being written.
	std::string takeId;
	int64_t takeFrames = 0;
	double takeSeconds = 0;
	uint64_t takeDropped = 0;
	size_t queuedBytes = 0;
	// The fault that ended capture for good (the source failed), if any.
	std::string error;
};

struct TakeResult {
	std::string id;
	int64_t frames = 0;
	double seconds = 0;
	int64_t audioFrames = 0;
	uint64_t dropped = 0; // frames missing from the device's sequence during the take
	bool committed = false;
	// Why the take was not committed, or ended early (a full disk): then the
	// message says what was kept and where.
	std::string error;
};

class TakeRecorder
{
public:
	// Borrows `corpus` (it must outlive the recorder), whose format must be
	// the sources'. `audio` may be null for a corpus without audio.
	static Result<std::unique_ptr<TakeRecorder>> create(Corpus &corpus,
	                                                    std::unique_ptr<FrameSource> video,
	                                                    std::unique_ptr<AudioSource> audio,
	                                                    const RecorderOptions &options = {});
	// Stops; a take in progress is committed with what was captured.
	~TakeRecorder();
	TakeRecorder(const TakeRecorder &) = delete;
	TakeRecorder &operator=(const TakeRecorder &) = delete;

	// A second consumer of what is captured (capture_tee.h), called on the
	// capture threads; set before start().
	void setMonitor(std::shared_ptr<CaptureMonitor> monitor);

	Status start();
	// Ends capture and the take in progress (committed). Safe more than once.
	void stop();

	// Starts a take at the next frame, or with `startAtNs` >= 0 at the first
	// frame captured at or after that time, which may be up to preRollMs in
	// the past (a take started by speech begins just before it). `maxFrames`
	// > 0 ends it by itself after that many frames (a take of a set length).
	// The take's folder is created here, so a bad or taken id is refused at once.
	Status beginTake(const TakeInfo &info, int64_t maxFrames = 0, int64_t startAtNs = -1);
	// Ends the take and waits until it is committed (or has failed). A take
	// that already ended by itself (maxFrames, the source's end, a full disk)
	// returns its result.
	Result<TakeResult> endTake();
	// Drops the take in progress (redo, skip): what was written is removed.
	Status discardTake();
	// The result of a take that ended by itself since the last call.
	std::optional<TakeResult> takeEnded();

	RecorderStats stats() const;
	const FrameFormat &videoFormat() const;

	// A copy of a captured frame for another thread (a preview, a framing
	// check): requestFrame() asks for the next one, takeFrame() hands it over
	// once it came: the JPEG as delivered, or else the decoded image.
	void requestFrame();
	bool takeFrame(std::vector<uint8_t> &jpeg, cv::Mat &bgr);

	struct Item;

private:
	TakeRecorder(Corpus &corpus, std::unique_ptr<FrameSource> video,
	             std::unique_ptr<AudioSource> audio, const RecorderOptions &options);

	void videoLoop();
	void audioLoop();
	void writerLoop();
	void push(std::unique_ptr<Item> item);
	std::unique_ptr<Item> spareItem();
	void recycle(std::unique_ptr<Item> item);

	// Writer-thread steps.
	void onFrame(Item &item, uint64_t endAtFrame, int64_t framePeriodNs);
	void onAudio(std::unique_ptr<Item> &item);
	int64_t writeAudio(Item &item, int64_t limitNs);
	void releaseAudio(int64_t limitNs);
	void keepForNextTake(std::unique_ptr<Item> item);
	void armTake(int64_t startAtNs, int64_t framePeriodNs);
	void keepFrame(std::unique_ptr<Item> &item);
	bool audioReached(int64_t ns) const;
	void startTake(const Item &first);
	void advanceTake(bool end, uint64_t endAtFrame, bool videoOver, bool audioOver,
	                 bool exiting, int64_t framePeriodNs);
	void beginFinishing(int64_t endNs);
	void finishTake(bool requested);
	void failTake(const Error &error);
	void deliver(TakeResult result, bool requested);

	Corpus &corpus_;
	std::unique_ptr<FrameSource> video_;
	std::unique_ptr<AudioSource> audio_;
	std::shared_ptr<CaptureMonitor> monitor_;
	RecorderOptions options_;
	int audioRate_ = 0;
	int audioChannels_ = 0;
	int64_t framePeriodNs_;

	std::thread videoThread_, audioThread_, writerThread_;
	std::atomic<bool> stopping_{ false };
	bool started_ = false;
	bool stopped_ = false;

	// Shared between the threads, under mutex_: the queue to the writer, the
	// items it recycles, the caller's requests and the writer's results.
	mutable std::mutex mutex_;
	std::condition_variable wake_;
	std::deque<std::unique_ptr<Item>> queue_;
	std::vector<std::unique_ptr<Item>> spare_;
	size_t queuedBytes_ = 0;
	size_t queuedFrames_ = 0;
	size_t queuedAudio_ = 0;
	bool videoDone_ = false;
	bool audioDone_ = false;
	bool writerExit_ = false;
	std::unique_ptr<TakeWriter> pendingTake_; // begun, not yet the writer's
	int64_t pendingMaxFrames_ = 0;
	int64_t pendingStartAtNs_ = -1;
	uint64_t pendingFromFrame_ = 0; // frames captured before beginTake
	uint64_t endAtFrame_ = 0;       // frames captured before endTake
	bool takeOpen_ = false;         // from beginTake until its result
	bool endRequested_ = false;
	bool discardRequested_ = false;
	std::optional<TakeResult> result_;     // of the take endTake waits for
	std::optional<TakeResult> autoResult_; // of a take that ended by itself
	std::condition_variable resultReady_;
	RecorderStats stats_;
	std::atomic<bool> frameWanted_{ false };
	bool frameReady_ = false; // under mutex_, with the two below
	std::vector<uint8_t> frameJpeg_;
	cv::Mat frameBgr_;
	int64_t lastSequence_ = -1;                       // video thread's, reset on reopen
	std::deque<int64_t> recentFrameNs_;               // the last second of frame times
	std::deque<std::pair<int64_t, int>> recentPeaks_; // (block time, peak)

	// The writer thread's own.
	std::unique_ptr<TakeWriter> take_;
	RecorderState state_ = RecorderState::Idle;
	int64_t maxFrames_ = 0;
	int64_t startAtNs_ = -1;       // the armed take's first frame is at or after this
	uint64_t fromFrame_ = 0;       // or else after this frame number
	uint64_t lastFrameNumber_ = 0; // of the last frame written
	uint64_t lastSeenFrame_ = 0;   // of the last frame the writer took from the queue
	int64_t lastSeenFrameNs_ = 0;  // and its time
	int64_t takeStartNs_ = 0;
	int64_t takeEndNs_ = 0;
	int64_t lastFrameNs_ = 0;
	int64_t finishingSinceNs_ = 0;
	bool audioStarted_ = false;
	int64_t audioStartNs_ = 0;
	int64_t audioWritten_ = 0; // sample frames written to the take
	bool takeFaulted_ = false;
	std::string takeFault_;
	uint64_t takeDropped_ = 0;
	std::deque<std::unique_ptr<Item>> audioRing_; // the last second, for a take's start
	std::deque<std::unique_ptr<Item>> heldAudio_; // the take's, ahead of its frames
	std::deque<std::unique_ptr<Item>> videoRing_; // the last preRollMs, while no take runs
	SpeechDetector speech_;                       // the audio thread's (results in stats_)
	std::vector<int16_t> silence_;
	int64_t lastFlushNs_ = 0;
};

} // namespace th
