#include "capture/take_audio_source.h"

#include "capture/corpus_layout.h"

namespace th {

TakeAudioSource::TakeAudioSource(std::unique_ptr<WavReader> reader, TakeInfo take, std::string uri)
        : FileAudioSource(std::move(reader), take.audioStartNs, std::move(uri)),
          take_(std::move(take))
{}

Result<std::unique_ptr<TakeAudioSource>>
TakeAudioSource::open(const Corpus &corpus, const std::string &id, const std::string &uri)
{
	Result<TakeInfo> take = corpus.readTake(id);
	if (!take)
		return take.error();
	const fs::path wav = corpus.takeDir(id) / corpus_file::kAudio;
	if (corpus.info().audioRate == 0)
		return Error{ ErrorCode::NotFound,
			      corpus.dir().string() + ": the corpus has no audio (audio_rate 0)" };
	auto reader = WavReader::open(wav);
	if (!reader)
		return reader.error();
	const AudioInfo &ai = (*reader)->info();
	if (ai.sampleRate != corpus.info().audioRate || ai.channels != corpus.info().audioChannels)
		return Error{ ErrorCode::Corrupt,
			      wav.string() + ": " + std::to_string(ai.sampleRate) + " Hz, " +
			              std::to_string(ai.channels) + " channels; the corpus says " +
			              std::to_string(corpus.info().audioRate) + " Hz, " +
			              std::to_string(corpus.info().audioChannels) };
	return std::unique_ptr<TakeAudioSource>(
	        new TakeAudioSource(std::move(*reader), std::move(*take),
	                            uri.empty() ? takeUri(corpus.dir(), id) : uri));
}

} // namespace th
