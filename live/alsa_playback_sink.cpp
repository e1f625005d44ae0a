#include "live/alsa_playback_sink.h"

#include "capture/source_factory.h"
#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(AlsaPlaybackSink)

namespace {

// A block a device has not taken in this long is given up: twice what a
// device holds by default, so a passing stall costs one block, not the stream.
constexpr int kWriteTimeoutMs = 250;
// What is queued at the end is played, for at most this long.
constexpr int kDrainTimeoutMs = 2000;

} // namespace

AlsaPlaybackSink::AlsaPlaybackSink(std::unique_ptr<AlsaPlayback> playback, std::string name)
        : playback_(std::move(playback)), name_(std::move(name))
{}

Result<std::unique_ptr<AlsaPlaybackSink>> AlsaPlaybackSink::open(const std::string &uri,
                                                                 const AudioFormat &format,
                                                                 const std::string &configText)
{
	const std::string name = "--play " + uri;
	if (format.sampleRate <= 0)
		return Error{ ErrorCode::InvalidArgument, name + ": there is no sound to play" };
	Result<SourceUri> u = parseSourceUri(uri);
	if (!u)
		return u.error();
	Result<AlsaPlaybackConfig> config = alsaPlaybackConfigFromUri(*u);
	if (!config)
		return config.error();
	config->configText = configText;
	Result<std::unique_ptr<AlsaPlayback>> p = AlsaPlayback::open(*config, format, uri);
	if (!p)
		return p.error();
	return std::unique_ptr<AlsaPlaybackSink>(new AlsaPlaybackSink(std::move(*p), name));
}

Status AlsaPlaybackSink::consume(const OutputFrame &frame)
{
	(void)frame;
	return {};
}

Status AlsaPlaybackSink::consumeAudio(const AudioBlock &block)
{
	// Once a device has stalled, it is not waited for again until it takes
	// sound: a device that stays stalled would otherwise hold every block
	// for the timeout, and the pipeline's audio behind it.
	Status s = playback_->write(block.samples, stalled_ ? 0 : kWriteTimeoutMs);
	if (!s && s.error().code() == ErrorCode::Timeout) {
		if (!stalled_)
			TH_LOG(AlsaPlaybackSink, Warning)
			        << s.error().message()
			        << "; blocks are dropped until it takes sound";
		stalled_ = true;
		stalls_.fetch_add(1, std::memory_order_relaxed);
		return {};
	}
	if (s && stalled_) {
		TH_LOG(AlsaPlaybackSink, Info) << name_ << ": the device takes sound again";
		stalled_ = false;
	}
	return s;
}

Status AlsaPlaybackSink::finish()
{
	return playback_->drain(kDrainTimeoutMs);
}

uint64_t AlsaPlaybackSink::faults() const
{
	return stalls_ + playback_->underruns();
}

} // namespace th
