#pragma once

// When someone is speaking, from the audio level alone: the recorder's
// automatic mode starts a take when speech begins and ends it after trailing
// silence. An energy detector against an adaptive noise floor; a head-mounted
// microphone sits centimetres from the mouth, so speech stands well above the
// room. Hand-written: it is a few lines, and the libraries that do voice
// activity detection (WebRTC's) are not Debian packages this project uses.

#include <cstdint>
#include <deque>
#include <span>
#include <utility>

namespace th {

struct SpeechDetectorOptions {
	double onDb = 15;            // speech: this far above the noise floor...
	double offDb = 8;            // ...and it lasts until the level falls below this
	int minSpeechMs = 60;        // loud for this long before it counts as speech
	int trailingSilenceMs = 700; // quiet for this long before speech has ended
	// The noise floor is the quietest level of this much recent audio: read
	// speech pauses between words far more often than that, and a room that
	// grows louder (or a stream that starts with digital silence) raises it
	// within this time.
	int floorWindowMs = 5000;
};

class SpeechDetector
{
public:
	explicit SpeechDetector(const SpeechDetectorOptions &options = {});

	// One block of interleaved S16 samples, its first sample at `startNs`.
	void feed(std::span<const int16_t> samples, int channels, int rate, int64_t startNs);

	bool speaking() const { return speaking_; }
	// Where the current (or the last) speech began, and where the silence
	// after it began (0 while speaking, or before any speech).
	int64_t speechStartNs() const { return speechStartNs_; }
	int64_t silenceStartNs() const { return silenceStartNs_; }
	double floorDb() const { return floorDb_; }

private:
	SpeechDetectorOptions options_;
	bool speaking_ = false;
	double floorDb_ = -100;
	// (end time, level) of recent blocks, levels increasing from the front:
	// the front is the window's minimum.
	std::deque<std::pair<int64_t, double>> window_;
	int64_t loudSinceNs_ = -1;  // start of the current run of loud blocks
	int64_t quietSinceNs_ = -1; // start of the current run of quiet blocks
	int64_t speechStartNs_ = 0;
	int64_t silenceStartNs_ = 0;
};

} // namespace th
