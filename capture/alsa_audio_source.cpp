#include "capture/alsa_audio_source.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <mutex>

#include <alsa/asoundlib.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include "capture/alsa_common.h"
#include "capture/source_factory.h"
#include "platform/clock.h"
#include "platform/log.h"

namespace th {

namespace {

std::string alsaError(int err)
{
	return alsa::errorText(err);
}

bool isLoss(int err)
{
	return alsa::isLoss(err);
}

} // namespace

Result<AlsaCaptureConfig> alsaConfigFromUri(const SourceUri &uri)
{
	Status keys = uri.checkQueryKeys({ "rate", "channels", "period_ms", "buffer_ms" });
	if (!keys)
		return keys.error();
	AlsaCaptureConfig config;
	config.pcm = uri.path;
	Result<int64_t> rate = uri.queryInt("rate", config.rate, 8000, 384000);
	if (!rate)
		return rate.error();
	Result<int64_t> channels = uri.queryInt("channels", config.channels, 1, 32);
	if (!channels)
		return channels.error();
	Result<int64_t> period = uri.queryInt("period_ms", config.periodMs, 1, 1000);
	if (!period)
		return period.error();
	Result<int64_t> buffer = uri.queryInt("buffer_ms", 4 * *period, 2, 10000);
	if (!buffer)
		return buffer.error();
	if (*buffer < 2 * *period)
		return Error{ ErrorCode::InvalidArgument,
			      uri.text + ": buffer_ms=" + std::to_string(*buffer) +
			              " must hold at least two periods of period_ms=" +
			              std::to_string(*period) };
	config.rate = static_cast<int>(*rate);
	config.channels = static_cast<int>(*channels);
	config.periodMs = static_cast<int>(*period);
	config.bufferMs = static_cast<int>(*buffer);
	return config;
}

AlsaAudioSource::AlsaAudioSource(snd_pcm_t *pcm, std::string uri, AlsaCaptureConfig config)
        : pcm_(pcm), uri_(std::move(uri)), config_(std::move(config))
{}

AlsaAudioSource::~AlsaAudioSource()
{
	if (pcm_) {
		snd_pcm_drop(pcm_);
		snd_pcm_close(pcm_);
	}
	if (interruptFd_ >= 0)
		close(interruptFd_);
}

Result<std::unique_ptr<AlsaAudioSource>> AlsaAudioSource::open(const AlsaCaptureConfig &config,
                                                               const std::string &uri)
{
	const std::string name = uri.empty() ? "alsa:" + config.pcm : uri;
	if (config.pcm.empty())
		return Error{ ErrorCode::InvalidArgument, name + ": no PCM name" };
	if (config.rate <= 0 || config.channels <= 0 || config.periodMs <= 0 ||
	    (config.bufferMs != 0 && config.bufferMs < 2 * config.periodMs))
		return Error{ ErrorCode::InvalidArgument,
			      name + ": rate, channels and period must be positive and the buffer "
			             "at least two periods" };
	alsa::routeLibMessages();
	snd_pcm_t *pcm = nullptr;
	const int err =
	        alsa::openPcm(&pcm, config.pcm, SND_PCM_STREAM_CAPTURE, 0, config.configText);
	if (err < 0)
		return Error{ err == -ENOENT || err == -ENODEV || err == -ENXIO
			              ? ErrorCode::NotFound
			              : ErrorCode::Device,
			      name + ": cannot open capture PCM \"" + config.pcm +
			              "\": " + alsaError(err) };
	std::unique_ptr<AlsaAudioSource> source(new AlsaAudioSource(pcm, name, config));
	Status st = source->configure();
	if (!st)
		return st.error();
	return source;
}

Error AlsaAudioSource::fault(int err, const std::string &what) const
{
	return { isLoss(err) ? ErrorCode::DeviceLost : ErrorCode::Device,
		 uri_ + ": " + what + ": " + alsaError(err) };
}

Status AlsaAudioSource::configure()
{
	snd_pcm_hw_params_t *hw = nullptr;
	snd_pcm_hw_params_alloca(&hw);
	int err = snd_pcm_hw_params_any(pcm_, hw);
	if (err < 0)
		return fault(err, "no hardware configuration");
	if ((err = snd_pcm_hw_params_set_access(pcm_, hw, SND_PCM_ACCESS_RW_INTERLEAVED)) < 0)
		return Error{ ErrorCode::Unsupported,
			      uri_ + ": the device cannot deliver interleaved reads: " +
			              alsaError(err) };
	if ((err = snd_pcm_hw_params_set_format(pcm_, hw, SND_PCM_FORMAT_S16_LE)) < 0)
		return Error{ ErrorCode::Unsupported,
			      uri_ +
			              ": the device cannot deliver S16_LE (use a plughw: or plug "
			              "PCM to convert): " +
			              alsaError(err) };
	if ((err = snd_pcm_hw_params_set_channels(pcm_, hw,
	                                          static_cast<unsigned>(config_.channels))) < 0) {
		unsigned lo = 0, hi = 0;
		snd_pcm_hw_params_get_channels_min(hw, &lo);
		snd_pcm_hw_params_get_channels_max(hw, &hi);
		return Error{ ErrorCode::Unsupported,
			      uri_ + ": the device cannot capture " +
			              std::to_string(config_.channels) + " channels (it offers " +
			              std::to_string(lo) + ".." + std::to_string(hi) + ")" };
	}
	unsigned rate = static_cast<unsigned>(config_.rate);
	if ((err = snd_pcm_hw_params_set_rate_near(pcm_, hw, &rate, nullptr)) < 0)
		return Error{ ErrorCode::Unsupported, uri_ + ": no sample rate near " +
			                                      std::to_string(config_.rate) + ": " +
			                                      alsaError(err) };
	// Period and buffer in frames at the rate the device agreed to; a period
	// is the latency floor, the buffer what an overrun has to exhaust.
	const int bufferMs = config_.bufferMs > 0 ? config_.bufferMs : 4 * config_.periodMs;
	// In 64 bits: open() takes a config that no URI parser has bounded.
	const uint64_t rate64 = rate;
	snd_pcm_uframes_t period = std::max<snd_pcm_uframes_t>(
	        1, static_cast<snd_pcm_uframes_t>(rate64 * static_cast<uint64_t>(config_.periodMs) /
	                                          1000));
	snd_pcm_uframes_t buffer = std::max<snd_pcm_uframes_t>(
	        2 * period,
	        static_cast<snd_pcm_uframes_t>(rate64 * static_cast<uint64_t>(bufferMs) / 1000));
	int dir = 0;
	if ((err = snd_pcm_hw_params_set_period_size_near(pcm_, hw, &period, &dir)) < 0)
		return Error{ ErrorCode::Unsupported, uri_ + ": no period near " +
			                                      std::to_string(config_.periodMs) +
			                                      " ms: " + alsaError(err) };
	if ((err = snd_pcm_hw_params_set_buffer_size_near(pcm_, hw, &buffer)) < 0)
		return Error{ ErrorCode::Unsupported, uri_ + ": no buffer near " +
			                                      std::to_string(bufferMs) +
			                                      " ms: " + alsaError(err) };
	if ((err = snd_pcm_hw_params(pcm_, hw)) < 0)
		return Error{ ErrorCode::Unsupported,
			      uri_ + ": the device refused the configuration: " + alsaError(err) };
	snd_pcm_hw_params_get_period_size(hw, &period, &dir);
	snd_pcm_hw_params_get_buffer_size(hw, &buffer);
	snd_pcm_hw_params_get_rate(hw, &rate, &dir);
	format_ = { static_cast<int>(rate), config_.channels };
	periodFrames_ = static_cast<int64_t>(period);
	bufferFrames_ = static_cast<int64_t>(buffer);

	snd_pcm_sw_params_t *sw = nullptr;
	snd_pcm_sw_params_alloca(&sw);
	if ((err = snd_pcm_sw_params_current(pcm_, sw)) < 0)
		return fault(err, "no software configuration");
	snd_pcm_sw_params_set_avail_min(pcm_, sw, period);
	snd_pcm_sw_params_set_start_threshold(pcm_, sw, 1);
	snd_pcm_sw_params_set_stop_threshold(pcm_, sw, buffer);
	snd_pcm_sw_params_set_tstamp_mode(pcm_, sw, SND_PCM_TSTAMP_ENABLE);
	if (snd_pcm_sw_params_set_tstamp_type(pcm_, sw, SND_PCM_TSTAMP_TYPE_MONOTONIC) < 0) {
		// An old kernel stamps on the wall clock, which would not match the video's.
		TH_LOG(alsa, Warning) << uri_ << ": no monotonic hardware timestamps; "
		                      << "stamping blocks when they are read";
		pcmTimestamps_ = false;
	}
	if ((err = snd_pcm_sw_params(pcm_, sw)) < 0)
		return fault(err, "the device refused the software configuration");

	interruptFd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
	if (interruptFd_ < 0)
		return Error{ ErrorCode::Io, uri_ + ": eventfd: " + std::strerror(errno) };
	const int count = snd_pcm_poll_descriptors_count(pcm_);
	if (count <= 0)
		return Error{ ErrorCode::Device, uri_ + ": the PCM has no poll descriptors" };
	pollFds_.resize(static_cast<size_t>(count) + 1);
	if ((err = snd_pcm_poll_descriptors(pcm_, pollFds_.data(), static_cast<unsigned>(count))) <
	    0)
		return fault(err, "no poll descriptors");
	pollFds_.back() = { interruptFd_, POLLIN, 0 };
	TH_LOG(alsa, Info) << uri_ << ": " << rate << " Hz, " << config_.channels
	                   << " channel(s), period " << period << ", buffer " << buffer
	                   << " frames";
	return {};
}

int64_t AlsaAudioSource::now() const
{
	return config_.clock ? config_.clock() : monotonicNs();
}

Status AlsaAudioSource::start()
{
	const snd_pcm_state_t state = snd_pcm_state(pcm_);
	if (state == SND_PCM_STATE_RUNNING)
		return {};
	if (state == SND_PCM_STATE_DISCONNECTED)
		return fault(-ENODEV, "the device is gone");
	int err = 0;
	if (state != SND_PCM_STATE_PREPARED && (err = snd_pcm_prepare(pcm_)) < 0)
		return fault(err, "cannot prepare capture");
	if ((err = snd_pcm_start(pcm_)) < 0)
		return fault(err, "cannot start capture");
	return {};
}

void AlsaAudioSource::interrupt()
{
	const uint64_t one = 1;
	// A full counter already wakes the reader, so a failed write loses nothing.
	[[maybe_unused]] ssize_t n = write(interruptFd_, &one, sizeof(one));
}

Status AlsaAudioSource::recover(int err, const char *where)
{
	if (err == -EPIPE) {
		// The buffer filled before we read it: the device stopped, and the
		// frames it could not store are lost. Restart and count the gap from
		// the timestamps of the blocks either side of it.
		overruns_++;
		gapPending_ = expectedNs_ >= 0;
		TH_LOG(alsa, Warning) << uri_ << ": overrun " << overruns_ << " (" << where << ")";
		const int e = snd_pcm_prepare(pcm_);
		if (e < 0)
			return fault(e, "cannot recover from an overrun");
		return {};
	}
	if (err == -EINTR || err == -EAGAIN)
		return {};
	return fault(err, where);
}

Result<bool> AlsaAudioSource::waitForAudio(int64_t deadlineNs)
{
	int timeoutMs = -1;
	if (deadlineNs >= 0) {
		const int64_t left = deadlineNs - monotonicNs();
		if (left <= 0)
			return Error{ ErrorCode::Timeout, uri_ + ": no audio before the deadline" };
		timeoutMs = static_cast<int>(std::min<int64_t>((left + 999999) / 1000000, 1 << 30));
	}
	const int n = poll(pollFds_.data(), static_cast<nfds_t>(pollFds_.size()), timeoutMs);
	if (n < 0) {
		if (errno == EINTR)
			return false;
		return Error{ ErrorCode::Io, uri_ + ": poll: " + std::strerror(errno) };
	}
	if (n == 0)
		return Error{ ErrorCode::Timeout, uri_ + ": no audio before the deadline" };
	if (pollFds_.back().revents & POLLIN) {
		uint64_t count = 0;
		[[maybe_unused]] ssize_t r = ::read(interruptFd_, &count, sizeof(count));
		return Error{ ErrorCode::Timeout, uri_ + ": read interrupted" };
	}
	unsigned short revents = 0;
	const int err = snd_pcm_poll_descriptors_revents(
	        pcm_, pollFds_.data(), static_cast<unsigned>(pollFds_.size() - 1), &revents);
	if (err < 0)
		return fault(err, "poll");
	// POLLERR means an overrun or a lost device; the state tells which, below.
	return (revents & (POLLIN | POLLERR)) != 0;
}

Result<bool> AlsaAudioSource::read(AudioBlock &block, size_t maxFrames)
{
	return readUntil(block, maxFrames, -1);
}

Result<bool> AlsaAudioSource::readUntil(AudioBlock &block, size_t maxFrames, int64_t deadlineNs)
{
	if (maxFrames == 0)
		return Error{ ErrorCode::InvalidArgument, uri_ + ": read of zero frames" };
	const size_t channels = static_cast<size_t>(format_.channels);
	for (;;) {
		const snd_pcm_state_t state = snd_pcm_state(pcm_);
		if (state == SND_PCM_STATE_DISCONNECTED)
			return fault(-ENODEV, "the device is gone");
		if (state == SND_PCM_STATE_SUSPENDED)
			return fault(-ESTRPIPE, "the device was suspended");
		if (state != SND_PCM_STATE_RUNNING && state != SND_PCM_STATE_XRUN) {
			Status st = start();
			if (!st)
				return st.error();
		}
		const snd_pcm_sframes_t avail = snd_pcm_avail_update(pcm_);
		if (avail < 0) {
			Status st = recover(static_cast<int>(avail), "avail");
			if (!st)
				return st.error();
			continue;
		}
		if (avail == 0) {
			Result<bool> woke = waitForAudio(deadlineNs);
			if (!woke)
				return woke.error();
			continue;
		}
		// The first unread frame was captured `pending` frames before the
		// moment the device last reported its position.
		snd_pcm_uframes_t pending = static_cast<snd_pcm_uframes_t>(avail);
		snd_htimestamp_t ts{};
		int64_t atNs = 0;
		if (!config_.clock && pcmTimestamps_ &&
		    snd_pcm_htimestamp(pcm_, &pending, &ts) == 0 &&
		    (ts.tv_sec != 0 || ts.tv_nsec != 0))
			atNs = static_cast<int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
		else {
			// alsa-lib's software plugins keep no hardware time: now is when
			// `avail` was true.
			pending = static_cast<snd_pcm_uframes_t>(avail);
			atNs = now();
		}
		const int64_t firstNs =
		        atNs - static_cast<int64_t>(pending) * kNsPerSecond / format_.sampleRate;

		const size_t want = std::min(maxFrames, static_cast<size_t>(avail));
		block.samples.resize(want * channels);
		const snd_pcm_sframes_t got = snd_pcm_readi(pcm_, block.samples.data(),
		                                            static_cast<snd_pcm_uframes_t>(want));
		if (got < 0) {
			Status st = recover(static_cast<int>(got), "read");
			if (!st)
				return st.error();
			continue;
		}
		if (got == 0)
			continue;
		block.samples.resize(static_cast<size_t>(got) * channels);

		block.lostFrames = 0;
		if (gapPending_) {
			// Frames are lost from where the last block ended to where this
			// one starts; the device's own position restarted at zero, so
			// only the clock spans the gap.
			const double gap = static_cast<double>(firstNs - expectedNs_) *
			                   format_.sampleRate / static_cast<double>(kNsPerSecond);
			block.lostFrames = std::max<int64_t>(0, std::llround(gap));
			lostFrames_ += block.lostFrames;
			nextFrame_ += block.lostFrames;
			gapPending_ = false;
			TH_LOG(alsa, Warning)
			        << uri_ << ": " << block.lostFrames << " frames lost in an overrun";
		}
		block.firstFrame = nextFrame_;
		block.timestampNs = firstNs;
		block.clock = AudioClock::Monotonic;
		nextFrame_ += got;
		expectedNs_ = firstNs + got * kNsPerSecond / format_.sampleRate;
		return true;
	}
}

AlsaDeviceList listAlsaCaptureDevices()
{
	alsa::routeLibMessages();
	AlsaDeviceList out;
	int card = -1;
	while (snd_card_next(&card) == 0 && card >= 0)
		out.cards++;
	void **hints = nullptr;
	if (snd_device_name_hint(-1, "pcm", &hints) == 0 && hints) {
		for (void **h = hints; *h; h++) {
			char *name = snd_device_name_get_hint(*h, "NAME");
			char *desc = snd_device_name_get_hint(*h, "DESC");
			char *ioid = snd_device_name_get_hint(*h, "IOID");
			// No IOID means the PCM does both directions.
			if (name && (!ioid || std::strcmp(ioid, "Input") == 0)) {
				std::string d = desc ? desc : "";
				std::replace(d.begin(), d.end(), '\n', ' ');
				out.devices.push_back({ name, d });
			}
			free(name);
			free(desc);
			free(ioid);
		}
		snd_device_name_free_hint(hints);
	}
	if (out.cards == 0)
		out.reason = out.devices.empty()
		                     ? "no sound card, and alsa-lib's configuration names no "
		                       "capture PCM"
		                     : "no sound card: the PCMs listed are alsa-lib's software "
		                       "plugins, which capture nothing real";
	else if (out.devices.empty())
		out.reason = std::to_string(out.cards) +
		             " sound card(s), but alsa-lib's configuration names no capture PCM";
	return out;
}

} // namespace th
