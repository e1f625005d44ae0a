#pragma once

// The avatar driven by speech (`talkinghead live --drive speech`): the audio
// the pipeline reads goes to the streaming phone recogniser
// (synth/speech/phone_recognizer.h) on a thread of its own; whenever a frame
// is due, the recogniser's partial hypothesis goes to the incremental
// synthesiser (synth/incremental_synthesiser.h), which emits it `lag` behind
// the audio; the pipeline renders what it emits.
//
// The audio waits in a ring of its own (the recogniser may lag behind a
// burst); a ring overrun loses the oldest audio for the recogniser only (the
// sinks still get every sample; the recogniser hears silence in its place),
// and is counted. Frames not taken in time are dropped, oldest first, and
// counted. Lossless (a replay processed in full), both wait instead.

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "live/audio_block_times.h"
#include "live/face_driver.h"
#include "platform/error.h"
#include "synth/codebook.h"
#include "synth/incremental_synthesiser.h"
#include "synth/speech/phone_recognizer.h"
#include "tracking/face_model.h"

namespace th {

struct SpeechDriverOptions {
	IncrementalSynthesisOptions synthesis;
	PhoneRecognizerOptions recognizer;
	// Audio the recogniser may fall behind by before the oldest is lost.
	double ringSeconds = 10;
	// Frames emitted and not yet taken before the oldest is dropped.
	size_t frameQueue = 64;
	// Nothing is lost: audio() waits for room in the ring, and the driver for
	// room in the frame queue (a replay processed in full, unpaced).
	bool lossless = false;
};

class SpeechDriver : public FaceDriver
{
public:
	// Borrows `codebook` (it must outlive the driver), which must be built
	// with `model` (InvalidArgument otherwise). Loads the recogniser (about
	// 0.3 s); its errors (NotFound for a missing model) pass through.
	static Result<std::unique_ptr<SpeechDriver>> create(const Codebook &codebook,
	                                                    const FaceModel &model,
	                                                    const SpeechDriverOptions &options);
	~SpeechDriver() override;

	std::string describe() const override;
	Status start(const AudioFormat &format) override;
	void audio(const AudioBlock &block) override;
	void audioEnded() override;
	Result<bool> next(DrivenFace &out, int timeoutMs) override;
	void interrupt() override;
	uint64_t dropped() const override;

	// Audio the recogniser lost to a full ring, in seconds.
	double audioLostSeconds() const;

private:
	SpeechDriver(const Codebook &codebook, const SpeechDriverOptions &options,
	             std::unique_ptr<PhoneRecognizer> recognizer,
	             IncrementalSynthesiser synthesiser);
	void run();
	Status feedAndEmit(std::span<const int16_t> samples, bool last);
	void pushEmitted();

	const Codebook &codebook_;
	SpeechDriverOptions options_;
	std::unique_ptr<PhoneRecognizer> recognizer_;
	IncrementalSynthesiser synthesiser_;
	AudioFormat format_;
	std::thread thread_;

	struct Emitted {
		DrivenFace face;
		bool used = false;
	};

	mutable std::mutex mutex_; // guards what follows
	std::condition_variable audioReady_, faceReady_, roomReady_;
	std::vector<int16_t> ring_; // capacity fixed at start()
	size_t ringStart_ = 0, ringSize_ = 0;
	bool heardAny_ = false;
	int64_t streamFirstFrame_ = 0; // the first block's first frame: time 0
	int64_t ringFirstFrame_ = 0;   // stream frame of the ring's first sample
	int64_t lostFrames_ = 0;
	AudioBlockTimes times_;
	std::vector<Emitted> faces_; // a ring of frameQueue
	size_t facesStart_ = 0, facesSize_ = 0;
	uint64_t droppedFaces_ = 0;
	bool ended_ = false, interrupted_ = false, done_ = false;
	std::optional<Error> error_;

	// The driver thread's own.
	int64_t fedFrames_ = 0;
	std::vector<int16_t> chunk_;
	std::vector<Label> hypothesis_;
};

} // namespace th
