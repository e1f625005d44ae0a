#pragma once

// Sound played through alsa-lib: alsa:<pcm>?latency_ms= as the output of
// `talkinghead live --play` (the text drive's voice, heard as the avatar says
// it). S16_LE, interleaved, at the stream's own rate and channels; alsa-lib's
// plug layer converts for the device. The PCM is non-blocking, so a stalled
// device makes a write fail after its timeout instead of hanging the caller;
// an underrun (the stream came late) is recovered and counted.

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "capture/audio_source.h"
#include "platform/error.h"

typedef struct _snd_pcm snd_pcm_t;

namespace th {

struct SourceUri;

struct AlsaPlaybackConfig {
	std::string pcm = "default"; // an alsa-lib PCM name
	// How much sound the device holds before it is heard: the delay it adds,
	// and the stall it rides out.
	int latencyMs = 100;
	// alsa-lib configuration text to look `pcm` up in instead of the system's
	// (a test's file plugin); empty: the system configuration.
	std::string configText;
};

// The query parameters of an alsa: URI (latency_ms), checked.
Result<AlsaPlaybackConfig> alsaPlaybackConfigFromUri(const SourceUri &uri);

class AlsaPlayback
{
public:
	// `uri` names it in messages; empty: "alsa:<pcm>". Errors: NotFound for
	// a PCM that does not exist, Device for one that refuses the format.
	static Result<std::unique_ptr<AlsaPlayback>> open(const AlsaPlaybackConfig &config,
	                                                  const AudioFormat &format,
	                                                  const std::string &uri = {});
	~AlsaPlayback();
	AlsaPlayback(const AlsaPlayback &) = delete;
	AlsaPlayback &operator=(const AlsaPlayback &) = delete;

	// Queues interleaved `samples` for playing, waiting for room up to
	// `timeoutMs` in all. Errors: Timeout when the device took no more in
	// that time (the rest is not played; the device stays open), DeviceLost,
	// Device.
	Status write(std::span<const int16_t> samples, int timeoutMs);
	// Plays what is queued, waiting up to `timeoutMs` (then drops the rest).
	Status drain(int timeoutMs);

	// Thread-safe.
	uint64_t underruns() const { return underruns_.load(std::memory_order_relaxed); }
	const std::string &uri() const { return uri_; }
	const AudioFormat &format() const { return format_; }

private:
	AlsaPlayback(snd_pcm_t *pcm, std::string uri, const AudioFormat &format);
	Error fault(int err, const std::string &what) const;

	snd_pcm_t *pcm_;
	std::string uri_;
	AudioFormat format_;
	std::atomic<uint64_t> underruns_{ 0 };
};

} // namespace th
