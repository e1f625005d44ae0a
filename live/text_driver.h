#pragma once

// The avatar driven by text (`talkinghead live --drive text`): lines spoken
// by espeak-ng (live/spoken_text.h) are animated as they sound. The phones of
// a line are known from the moment the voice takes it up, before it sounds,
// so nothing is recognised and nothing waits: frame f is made once the audio
// reaches f / fps, by the incremental synthesiser (synth/incremental_
// synthesiser.h) told that `lag` more has been heard, its look-ahead filled
// with the phones the voice is about to speak. The frames are those of the
// offline synthesiser of the whole stream (to the smoothing spline's reach
// beyond the look-ahead), in step with the sound.
//
// The work is done in next(), on the thread that takes the faces. A frame is
// made from the lines that start before its instant plus the lag, whatever the
// audio blocks were, and the voice takes a line up at least its lead before it
// sounds, so the same lines give the same frames.

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "live/audio_block_times.h"
#include "live/face_driver.h"
#include "live/spoken_text.h"
#include "platform/error.h"
#include "synth/codebook.h"
#include "synth/incremental_synthesiser.h"
#include "tracking/face_model.h"

namespace th {

struct TextDriverOptions {
	// lagSeconds is the look-ahead: how far ahead of the sound the phones
	// are planned. The voice's lead must be at least as long.
	IncrementalSynthesisOptions synthesis;
	// An unpaced voice (a replay processed in full) runs as fast as espeak-ng
	// speaks: audio() then waits while the sound heard is this far ahead of
	// the frames made, so that the voice never forgets a line the driver
	// still needs and the sinks never hold more than this of sound.
	bool lossless = false;
	double maxAheadSeconds = 2;
};

class TextDriver : public FaceDriver
{
public:
	// Borrows `codebook` (it must outlive the driver), which must be built
	// with `model`; shares `voice`, whose audioSource() the pipeline reads.
	// Errors (InvalidArgument): another model's codebook, a voice whose lead
	// is shorter than the look-ahead; and Synthesiser::create()'s.
	static Result<std::unique_ptr<TextDriver>> create(const Codebook &codebook,
	                                                  const FaceModel &model,
	                                                  std::shared_ptr<SpokenText> voice,
	                                                  const TextDriverOptions &options);
	~TextDriver() override;

	std::string describe() const override;
	Status start(const AudioFormat &format) override;
	void audio(const AudioBlock &block) override;
	void audioEnded() override;
	Result<bool> next(DrivenFace &out, int timeoutMs) override;
	void interrupt() override;

private:
	TextDriver(const Codebook &codebook, std::shared_ptr<SpokenText> voice,
	           const TextDriverOptions &options, IncrementalSynthesiser synthesiser);
	// The phones from the stream's start to sample frame `horizon`, into
	// hypothesis_ (seconds from the stream's first sample).
	void hypothesisUpTo(int64_t horizon);
	// The sound the next frame needs, in sample frames from the first.
	int64_t neededSample() const;
	// The frames the synthesiser emitted, stamped, onto ready_.
	void collect();

	const Codebook &codebook_;
	std::shared_ptr<SpokenText> voice_;
	TextDriverOptions options_;
	IncrementalSynthesiser synthesiser_;
	AudioFormat format_;
	int64_t lagFrames_ = 0;

	std::mutex mutex_; // guards what follows
	std::condition_variable heard_, room_;
	int64_t madeUpTo_ = 0; // the sound the frames made so far needed
	AudioBlockTimes times_;
	bool heardAny_ = false;
	int64_t streamFirstFrame_ = 0;
	int64_t heardFrames_ = 0; // sample frames heard since the first
	bool ended_ = false, interrupted_ = false;

	// The taking thread's own.
	bool finished_ = false;
	std::vector<SpokenLine> lines_;
	std::vector<Label> hypothesis_;
	std::vector<DrivenFace> ready_;
	size_t readyNext_ = 0, readyCount_ = 0;
};

} // namespace th
