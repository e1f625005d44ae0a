#include "synth/speech/corpus_alignment.h"

#include <mutex>
#include <optional>

#include "capture/corpus_layout.h"
#include "platform/parallel.h"
#include "platform/wav.h"

namespace th {

Result<std::vector<Label>> alignTake(ForcedAligner &aligner, const Corpus &corpus,
                                     const std::string &id)
{
	const fs::path dir = corpus.takeDir(id);
	Result<std::string> transcript = readFile(dir / corpus_file::kTranscript, 1 << 20);
	if (!transcript)
		return transcript.error().withContext("take " + id);
	Result<AudioClip> clip = readWav(dir / corpus_file::kAudio);
	if (!clip)
		return clip.error().withContext("take " + id);
	Result<std::vector<Label>> labels = aligner.align(*clip, *transcript);
	if (!labels)
		return labels.error().withContext("take " + id + " (" +
		                                  (dir / corpus_file::kAudio).string() + ")");
	return labels;
}

std::vector<Result<std::vector<Label>>> alignTakes(ForcedAligner &aligner, const Corpus &corpus,
                                                   const std::vector<std::string> &ids, int threads,
                                                   const TakeProgress &progress)
{
	std::vector<std::optional<Result<std::vector<Label>>>> results(ids.size());
	std::mutex mutex;
	int done = 0;
	parallelFor(ids.size(), threads, [&](size_t i) {
		Result<std::vector<Label>> r = alignTake(aligner, corpus, ids[i]);
		std::lock_guard lock(mutex);
		results[i].emplace(std::move(r));
		++done;
		if (progress)
			progress(done, static_cast<int>(ids.size()), ids[i]);
	});
	std::vector<Result<std::vector<Label>>> out;
	out.reserve(ids.size());
	for (std::optional<Result<std::vector<Label>>> &r : results)
		out.push_back(std::move(*r));
	return out;
}

Result<std::vector<Result<std::vector<Label>>>> alignCorpus(const ForcedAlignerOptions &options,
                                                            const Corpus &corpus, int threads,
                                                            const TakeProgress &progress)
{
	Result<std::unique_ptr<ForcedAligner>> aligner = ForcedAligner::create(options);
	if (!aligner)
		return aligner.error();
	return alignTakes(**aligner, corpus, corpus.info().takes, threads, progress);
}

} // namespace th
