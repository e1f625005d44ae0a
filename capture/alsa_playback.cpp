#include "capture/alsa_playback.h"

#include <algorithm>
#include <cerrno>

#include <alsa/asoundlib.h>

#include "capture/alsa_common.h"
#include "capture/source_factory.h"
#include "platform/clock.h"

namespace th {

Result<AlsaPlaybackConfig> alsaPlaybackConfigFromUri(const SourceUri &uri)
{
	if (uri.scheme != "alsa")
		return Error{ ErrorCode::InvalidArgument,
			      uri.text + ": sound is played on an ALSA device (alsa:PCM, "
			                 "alsa:default)" };
	if (Status keys = uri.checkQueryKeys({ "latency_ms" }); !keys)
		return keys.error();
	AlsaPlaybackConfig config;
	config.pcm = uri.path;
	if (config.pcm.empty())
		return Error{ ErrorCode::InvalidArgument, uri.text + ": no PCM name" };
	Result<int64_t> latency = uri.queryInt("latency_ms", config.latencyMs, 10, 2000);
	if (!latency)
		return latency.error();
	config.latencyMs = static_cast<int>(*latency);
	return config;
}

AlsaPlayback::AlsaPlayback(snd_pcm_t *pcm, std::string uri, const AudioFormat &format)
        : pcm_(pcm), uri_(std::move(uri)), format_(format)
{}

AlsaPlayback::~AlsaPlayback()
{
	if (pcm_) {
		snd_pcm_drop(pcm_);
		snd_pcm_close(pcm_);
	}
}

Result<std::unique_ptr<AlsaPlayback>> AlsaPlayback::open(const AlsaPlaybackConfig &config,
                                                         const AudioFormat &format,
                                                         const std::string &uri)
{
	const std::string name = uri.empty() ? "alsa:" + config.pcm : uri;
	if (format.sampleRate <= 0 || format.channels <= 0)
		return Error{ ErrorCode::InvalidArgument, name + ": no sound to play" };
	if (config.latencyMs <= 0)
		return Error{ ErrorCode::InvalidArgument, name + ": the latency must be positive" };
	alsa::routeLibMessages();
	snd_pcm_t *pcm = nullptr;
	int err = alsa::openPcm(&pcm, config.pcm, SND_PCM_STREAM_PLAYBACK, SND_PCM_NONBLOCK,
	                        config.configText);
	if (err < 0)
		return Error{ err == -ENOENT || err == -ENODEV || err == -ENXIO
			              ? ErrorCode::NotFound
			              : ErrorCode::Device,
			      name + ": cannot open playback PCM \"" + config.pcm +
			              "\": " + alsa::errorText(err) };
	std::unique_ptr<AlsaPlayback> p(new AlsaPlayback(pcm, name, format));
	// Resampling allowed: a device that does not play the voice's 22050 Hz
	// plays it converted.
	err = snd_pcm_set_params(pcm, SND_PCM_FORMAT_S16_LE, SND_PCM_ACCESS_RW_INTERLEAVED,
	                         static_cast<unsigned>(format.channels),
	                         static_cast<unsigned>(format.sampleRate), 1,
	                         static_cast<unsigned>(config.latencyMs) * 1000u);
	if (err < 0)
		return p->fault(err, "cannot play " + std::to_string(format.channels) +
		                             " channel(s) of S16 at " +
		                             std::to_string(format.sampleRate) + " Hz");
	return p;
}

Error AlsaPlayback::fault(int err, const std::string &what) const
{
	return { alsa::isLoss(err) ? ErrorCode::DeviceLost : ErrorCode::Device,
		 uri_ + ": " + what + ": " + alsa::errorText(err) };
}

Status AlsaPlayback::write(std::span<const int16_t> samples, int timeoutMs)
{
	const size_t ch = static_cast<size_t>(format_.channels);
	const int16_t *at = samples.data();
	snd_pcm_uframes_t left = samples.size() / ch;
	const int64_t deadline = monotonicNs() + static_cast<int64_t>(timeoutMs) * 1'000'000;
	while (left > 0) {
		const snd_pcm_sframes_t n = snd_pcm_writei(pcm_, at, left);
		if (n >= 0) {
			at += static_cast<size_t>(n) * ch;
			left -= static_cast<snd_pcm_uframes_t>(n);
			continue;
		}
		const int err = static_cast<int>(n);
		if (err == -EAGAIN) {
			const int64_t now = monotonicNs();
			if (now >= deadline)
				return Error{ ErrorCode::Timeout,
					      uri_ + ": the device took no sound for " +
					              std::to_string(timeoutMs) + " ms" };
			snd_pcm_wait(pcm_, static_cast<int>(std::max<int64_t>(
			                           1, (deadline - now) / 1'000'000)));
			continue;
		}
		if (err == -EPIPE) {
			// The sound came late: the device ran dry and stopped. Start it
			// again with what comes next.
			++underruns_;
			if (const int e = snd_pcm_prepare(pcm_); e < 0)
				return fault(e, "cannot recover from an underrun");
			continue;
		}
		if (alsa::isLoss(err))
			return fault(err, "the device is gone");
		if (const int e = snd_pcm_recover(pcm_, err, 1); e < 0)
			return fault(err, "cannot play");
	}
	return {};
}

Status AlsaPlayback::drain(int timeoutMs)
{
	// Non-blocking, drain() only starts draining: wait for it with a bound.
	int err = snd_pcm_drain(pcm_);
	if (err < 0 && err != -EAGAIN) {
		if (alsa::isLoss(err))
			return fault(err, "the device is gone");
		return {}; // nothing was playing (an underrun, or never started)
	}
	const int64_t deadline = monotonicNs() + static_cast<int64_t>(timeoutMs) * 1'000'000;
	while (snd_pcm_state(pcm_) == SND_PCM_STATE_DRAINING) {
		if (monotonicNs() >= deadline) {
			snd_pcm_drop(pcm_);
			return Error{ ErrorCode::Timeout,
				      uri_ + ": the device did not finish playing in " +
				              std::to_string(timeoutMs) + " ms" };
		}
		snd_pcm_wait(pcm_, 10);
	}
	return {};
}

} // namespace th
