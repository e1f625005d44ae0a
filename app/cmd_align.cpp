// talkinghead align: phone labels for every take of a corpus, by forced
// alignment of its audio to its transcript.

#include <cstdio>

#include "app/cli.h"
#include "capture/corpus_layout.h"
#include "synth/speech/corpus_alignment.h"

namespace th::cli {

namespace {

struct AlignArgs {
	std::string corpus;
	std::string labels = corpus_file::kPhones;
	ForcedAlignerOptions aligner;
	int threads = 0;
	bool force = false;
	bool quiet = false;
};

int runAlign(const AlignArgs &args)
{
	// A take's own recording and metadata are never label files, whatever --force
	// says: replacing them would destroy the take.
	for (const char *own : corpus_file::kNotLabels)
		if (args.labels == own)
			return fail("--labels " + args.labels +
			                    ": that is a take's own file, not a label file; choose "
			                    "another name (aligned.lab, say)",
			            kExitUsage);
	if (args.labels.empty() || args.labels.find('/') != std::string::npos ||
	    args.labels == "." || args.labels == "..")
		return fail("--labels takes a file name (written into each take folder), not '" +
		                    args.labels + "'",
		            kExitUsage);
	Result<Corpus> corpus = Corpus::open(args.corpus);
	if (!corpus)
		return fail(corpus.error());
	const std::vector<std::string> &ids = corpus->info().takes;
	if (ids.empty())
		return fail(args.corpus + ": the corpus has no takes to align");

	// Labels already there may be ground truth or hand corrections: refuse
	// before aligning anything rather than lose them.
	if (!args.force) {
		std::vector<std::string> existing;
		for (const std::string &id : ids) {
			std::error_code ec;
			if (fs::exists(corpus->takeDir(id) / args.labels, ec))
				existing.push_back(id);
		}
		if (!existing.empty())
			return fail(std::to_string(existing.size()) + " of " +
			            std::to_string(ids.size()) + " takes already have " +
			            args.labels + " (" +
			            (corpus->takeDir(existing.front()) / args.labels).string() +
			            (existing.size() > 1 ? ", ..." : "") +
			            "); not overwritten: pass --force to replace them, or --labels "
			            "NAME "
			            "to write another file");
	}

	Result<std::vector<Result<std::vector<Label>>>> aligned =
	        alignCorpus(args.aligner, *corpus, args.threads, takeProgress("align", args.quiet));
	if (!aligned)
		return fail(aligned.error());
	const std::vector<Result<std::vector<Label>>> &results = *aligned;

	int failed = 0;
	size_t phones = 0;
	for (size_t i = 0; i < ids.size(); ++i) {
		Status s = results[i] ? writeHtkLabels(corpus->takeDir(ids[i]) / args.labels,
		                                       *results[i])
		                      : Status(results[i].error());
		if (!s) {
			fail(s.error());
			++failed;
			continue;
		}
		phones += results[i]->size();
	}
	std::printf("aligned %zu of %zu takes (%zu labels) into %s\n", ids.size() - failed,
	            ids.size(), phones, args.labels.c_str());
	if (failed)
		return fail(std::to_string(failed) + " takes could not be aligned");
	return kExitOk;
}

} // namespace

void addAlignCommand(CLI::App &app, int &exitCode)
{
	auto args = std::make_shared<AlignArgs>();
	CLI::App *cmd = addCommand(
	        app, "align", "Force-align every take's audio to its transcript (pocketsphinx)",
	        "Label every take of a corpus with phones: forced alignment of audio.wav to\n"
	        "transcript.txt with pocketsphinx (en-us model), pronunciations from the CMU\n"
	        "dictionary (espeak-ng for words it lacks). Writes HTK labels (ARPAbet phones\n"
	        "and sil) into each take folder; an existing file is kept unless --force.");
	cmd->add_option("--corpus", args->corpus, "Corpus to align")->required();
	cmd->add_option("--labels", args->labels, "Label file name in each take folder")
	        ->capture_default_str();
	cmd->add_flag("--force", args->force, "Overwrite existing label files");
	addAlignerOptions(*cmd, args->aligner);
	cmd->add_option("--threads", args->threads, "Workers (0: every core)")
	        ->capture_default_str()
	        ->check(CLI::NonNegativeNumber);
	cmd->add_flag("-q,--quiet", args->quiet, "No progress on stderr");
	cmd->callback([args, &exitCode] { exitCode = runAlign(*args); });
}

} // namespace th::cli
