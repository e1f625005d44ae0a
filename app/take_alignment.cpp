#include "app/take_alignment.h"

#include <cstdio>
#include <mutex>
#include <optional>

#include "platform/parallel.h"
#include "platform/wav.h"

namespace th::cli {

Result<std::vector<Label>> alignTake(ForcedAligner &aligner, const Corpus &corpus,
                                     const std::string &id)
{
	const fs::path dir = corpus.takeDir(id);
	Result<std::string> transcript = readFile(dir / "transcript.txt", 1 << 20);
	if (!transcript)
		return transcript.error().withContext("take " + id);
	Result<AudioClip> clip = readWav(dir / "audio.wav");
	if (!clip)
		return clip.error().withContext("take " + id);
	Result<std::vector<Label>> labels = aligner.align(*clip, *transcript);
	if (!labels)
		return labels.error().withContext("take " + id + " (" +
		                                  (dir / "audio.wav").string() + ")");
	return labels;
}

std::vector<Result<std::vector<Label>>>
alignTakes(ForcedAligner &aligner, const Corpus &corpus, const std::vector<std::string> &ids,
           int threads, const std::function<void(int, int, const std::string &)> &progress)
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

void addAlignerOptions(CLI::App &cmd, ForcedAlignerOptions &options)
{
	cmd.add_option("--shift-ms", options.boundaryShiftMs,
	               "Move every aligned boundary by this much (the bias correction)")
	        ->capture_default_str()
	        ->check(CLI::Range(-100.0, 100.0));
	cmd.add_option("--pause-penalty", options.pausePenaltyNats,
	               "What a pause between two words costs, in nats of acoustic "
	               "log-likelihood (0: pauses are free)")
	        ->capture_default_str()
	        ->check(CLI::Range(0.0, 100.0));
	cmd.add_flag("--espeak-alternatives", options.espeakAlternatives,
	             "Also offer espeak-ng's pronunciation of words the dictionary has");
}

Result<std::vector<Result<std::vector<Label>>>> alignCorpus(const ForcedAlignerOptions &options,
                                                            const Corpus &corpus, int threads,
                                                            const std::string &command, bool quiet)
{
	Result<std::unique_ptr<ForcedAligner>> aligner = ForcedAligner::create(options);
	if (!aligner)
		return aligner.error();
	auto progress = [&](int done, int all, const std::string &id) {
		if (!quiet)
			std::fprintf(stderr, "\r%s: %d/%d takes (%s)   %s", command.c_str(), done,
			             all, id.c_str(), done == all ? "\n" : "");
	};
	return alignTakes(**aligner, corpus, corpus.info().takes, threads, progress);
}

} // namespace th::cli
