#pragma once

// Audio from a sound card through alsa-lib: alsa:<pcm>?rate=&channels=&period_ms=&buffer_ms=
// S16_LE, interleaved, in periods sized for low latency. An overrun is
// recovered and counted, and the frames it lost are counted into the next
// block's firstFrame; timestamps are on CLOCK_MONOTONIC.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <poll.h>

#include "capture/audio_source.h"

// alsa-lib's own handle type, declared as <alsa/pcm.h> does, to keep its
// headers out of ours.
typedef struct _snd_pcm snd_pcm_t;

namespace th {

struct SourceUri;

struct AlsaCaptureConfig {
	std::string pcm = "default"; // an alsa-lib PCM name: "default", "hw:1,0", "plughw:1"
	int rate = 48000;
	int channels = 1;
	int periodMs = 10;
	int bufferMs = 0; // 0: four periods
	// alsa-lib configuration text to look `pcm` up in instead of the system's
	// (a test's file plugin); empty: the system configuration.
	std::string configText;
	// The clock to stamp blocks on (ns), read when the frames available are
	// counted, in place of the PCM's own; a test's card has its own time.
	// Null: the PCM's hardware timestamps (CLOCK_MONOTONIC), or CLOCK_MONOTONIC
	// read by us for alsa-lib's software plugins, which keep none.
	std::function<int64_t()> clock;
};

// The query parameters of an alsa: URI, checked, into a configuration.
Result<AlsaCaptureConfig> alsaConfigFromUri(const SourceUri &uri);

class AlsaAudioSource : public AudioSource
{
public:
	// `uri` names the source in messages; empty: "alsa:<pcm>".
	static Result<std::unique_ptr<AlsaAudioSource>> open(const AlsaCaptureConfig &config,
	                                                     const std::string &uri = {});
	~AlsaAudioSource() override;
	AlsaAudioSource(const AlsaAudioSource &) = delete;
	AlsaAudioSource &operator=(const AlsaAudioSource &) = delete;

	const AudioFormat &format() const override { return format_; }
	Result<bool> read(AudioBlock &block, size_t maxFrames) override;
	Result<bool> readUntil(AudioBlock &block, size_t maxFrames, int64_t deadlineNs) override;
	void interrupt() override;
	const std::string &uri() const override { return uri_; }

	// Starts capture now instead of at the first read (to align it with video).
	Status start();

	// What the device agreed to, in frames.
	int64_t periodFrames() const { return periodFrames_; }
	int64_t bufferFrames() const { return bufferFrames_; }
	// Overruns recovered so far, and the sample frames they lost in all.
	int64_t overruns() const { return overruns_; }
	int64_t lostFrames() const { return lostFrames_; }

private:
	AlsaAudioSource(snd_pcm_t *pcm, std::string uri, AlsaCaptureConfig config);
	Status configure();
	Status recover(int err, const char *where);
	Result<bool> waitForAudio(int64_t deadlineNs);
	int64_t now() const;
	Error fault(int err, const std::string &what) const;

	snd_pcm_t *pcm_;
	std::string uri_;
	AlsaCaptureConfig config_;
	AudioFormat format_;
	int64_t periodFrames_ = 0;
	int64_t bufferFrames_ = 0;
	bool pcmTimestamps_ = true;   // the PCM's htstamp is on CLOCK_MONOTONIC
	int interruptFd_ = -1;        // an eventfd that interrupt() makes readable
	std::vector<pollfd> pollFds_; // the PCM's descriptors, then interruptFd_

	int64_t nextFrame_ = 0;   // firstFrame of the next block
	int64_t expectedNs_ = -1; // when that frame was due, or -1 before the first block
	bool gapPending_ = false; // an overrun happened since the last block
	int64_t overruns_ = 0;
	int64_t lostFrames_ = 0;
};

struct AlsaDeviceInfo {
	std::string name;        // what goes after "alsa:"
	std::string description; // alsa-lib's, one line
};

struct AlsaDeviceList {
	std::vector<AlsaDeviceInfo> devices; // PCMs that can capture
	int cards = 0;                       // sound cards the kernel has
	std::string reason; // when `cards` is 0 or `devices` empty: why, in a sentence
};

// The capture PCMs alsa-lib knows (its device name hints) and the sound cards.
AlsaDeviceList listAlsaCaptureDevices();

} // namespace th
