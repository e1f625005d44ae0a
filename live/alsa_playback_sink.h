#pragma once

// `talkinghead live --play alsa:PCM`: the sound the pipeline reads, played
// on a sound card as it goes to the other sinks (the text drive's voice; or
// the captured sound, monitored). A device that stalls costs the block it
// would not take, after 250 ms, and every block after it at once until it
// takes sound again (each counted, as an underrun is); a device that is gone
// ends this sink alone, reported.

#include <atomic>
#include <memory>
#include <string>

#include "capture/alsa_playback.h"
#include "live/live_sink.h"

namespace th {

class AlsaPlaybackSink : public LiveSink
{
public:
	// `uri`: alsa:PCM[?latency_ms=]. Errors: as AlsaPlayback::open().
	static Result<std::unique_ptr<AlsaPlaybackSink>>
	open(const std::string &uri, const AudioFormat &format, const std::string &configText = {});

	const std::string &name() const override { return name_; }
	Status consume(const OutputFrame &frame) override;
	bool wantsAudio() const override { return true; }
	Status consumeAudio(const AudioBlock &block) override;
	Status finish() override;
	// Underruns and blocks a stalled device did not take.
	uint64_t faults() const override;

private:
	AlsaPlaybackSink(std::unique_ptr<AlsaPlayback> playback, std::string name);

	std::unique_ptr<AlsaPlayback> playback_;
	std::string name_;
	std::atomic<uint64_t> stalls_{ 0 };
	bool stalled_ = false; // the sink thread's own
};

} // namespace th
