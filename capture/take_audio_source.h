#pragma once

// The audio of a recorded take (audio.wav), in blocks timestamped on the
// take's capture clock: the first sample at take.json's audio_start_ns, the
// same clock as frames.csv.

#include <memory>

#include "capture/corpus.h"
#include "capture/file_audio_source.h"

namespace th {

class TakeAudioSource : public FileAudioSource
{
public:
	// `uri` is what uri() reports; empty: "take:<corpus dir>/<id>".
	static Result<std::unique_ptr<TakeAudioSource>>
	open(const Corpus &corpus, const std::string &id, const std::string &uri = {});

	const TakeInfo &take() const { return take_; }

private:
	TakeAudioSource(std::unique_ptr<WavReader> reader, TakeInfo take, std::string uri);

	TakeInfo take_;
};

} // namespace th
