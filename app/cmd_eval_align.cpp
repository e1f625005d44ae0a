// talkinghead eval align: the forced aligner against a corpus's own phone
// labels (the fixture corpus's are espeak-ng's times, i.e. ground truth).

#include <cstdio>

#include <nlohmann/json.hpp>

#include "app/cli.h"
#include "capture/corpus_layout.h"
#include "synth/speech/alignment_evaluation.h"

namespace th::cli {

namespace {

struct EvalAlignArgs {
	std::string corpus, json;
	std::string truth = corpus_file::kPhones;
	ForcedAlignerOptions aligner;
	int threads = 0;
	bool quiet = false;
};

nlohmann::json statsJson(const BoundaryStats &s)
{
	return { { "boundaries", s.count },     { "mean_ms", s.meanMs },
		 { "median_ms", s.medianMs },   { "within_20ms", s.within20 },
		 { "within_50ms", s.within50 }, { "bias_ms", s.biasMs },
		 { "max_ms", s.maxMs } };
}

int runEvalAlign(const EvalAlignArgs &args)
{
	Result<Corpus> corpus = Corpus::open(args.corpus);
	if (!corpus)
		return fail(corpus.error());
	Result<AlignmentEvaluation> e =
	        evaluateAlignment(*corpus, args.truth, args.aligner, args.threads,
	                          takeProgress("eval align", args.quiet));
	if (!e)
		return fail(e.error());
	const BoundaryStats &s = e->overall;
	nlohmann::json j = statsJson(s);
	j["corpus"] = args.corpus;
	j["takes"] = e->takes;
	j["takes_aligned"] = e->aligned;
	j["takes_same_phones"] = e->samePhones;
	j["truth_phones"] = e->truthPhones;
	j["matched_phones"] = e->matchedPhones;
	j["truth_inner_pauses"] = e->truthInnerPauses;
	j["aligned_inner_pauses"] = e->alignedInnerPauses;
	j["boundary_shift_ms"] = args.aligner.boundaryShiftMs;
	j["pause_penalty_nats"] = args.aligner.pausePenaltyNats;
	j["failures"] = e->failures;
	nlohmann::json classes = nlohmann::json::object();
	for (const auto &[name, stats] : e->byClass)
		classes[name] = statsJson(stats);
	j["by_class"] = classes;
	nlohmann::json perTake = nlohmann::json::object();
	for (const TakeAlignmentFigures &t : e->perTake) {
		perTake[t.id] = statsJson(t.stats);
		perTake[t.id]["same_phones"] = t.samePhones;
	}
	j["per_take"] = perTake;
	if (!args.json.empty()) {
		Status w = writeFileAtomic(args.json, j.dump(2) + "\n");
		if (!w)
			return fail(w.error());
	}
	std::printf("eval align: %d of %zu takes aligned (%d with the true phone sequence); "
	            "%zu boundaries: mean %.1f ms, median %.1f ms, %.1f%% within 20 ms, %.1f%% "
	            "within 50 ms, bias %+.1f ms\n",
	            e->aligned, e->takes, e->samePhones, s.count, s.meanMs, s.medianMs,
	            100 * s.within20, 100 * s.within50, s.biasMs);
	for (const std::string &f : e->failures)
		std::fprintf(stderr, "talkinghead: %s\n", f.c_str());
	return e->failures.empty() ? kExitOk : kExitFailure;
}

} // namespace

void addEvalAlignCommand(CLI::App &eval, int &exitCode)
{
	auto args = std::make_shared<EvalAlignArgs>();
	CLI::App *cmd = addCommand(
	        eval, "align", "Measure forced alignment against each take's label file",
	        "Align every take in memory and compare with the take's label file as ground\n"
	        "truth: absolute error of every phone boundary (each phone's start, and its end\n"
	        "before a pause), its mean, median and the share within 20 and 50 ms, overall\n"
	        "and per phone class. Prints a summary; --json writes the figures.");
	cmd->add_option("--corpus", args->corpus, "Corpus with ground-truth labels")->required();
	cmd->add_option("--truth", args->truth, "Ground-truth label file in each take folder")
	        ->capture_default_str();
	cmd->add_option("--json", args->json, "Write the figures here");
	addAlignerOptions(*cmd, args->aligner);
	cmd->add_option("--threads", args->threads, "Workers (0: every core)")
	        ->capture_default_str()
	        ->check(CLI::NonNegativeNumber);
	cmd->add_flag("-q,--quiet", args->quiet, "No progress on stderr");
	cmd->callback([args, &exitCode] { exitCode = runEvalAlign(*args); });
}

} // namespace th::cli
