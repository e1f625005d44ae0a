// talkinghead eval align: the forced aligner against a corpus's own phone
// labels (the fixture corpus's are espeak-ng's times, i.e. ground truth).

#include <cstdio>
#include <map>

#include <nlohmann/json.hpp>

#include "app/cli.h"
#include "capture/corpus_layout.h"
#include "synth/speech/alignment_error.h"
#include "synth/speech/corpus_alignment.h"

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

// Pauses between phones (not at the ends).
int innerPauses(const std::vector<Label> &labels)
{
	int n = 0;
	for (size_t i = 1; i + 1 < labels.size(); ++i)
		n += labels[i].name == "sil";
	return n;
}

int runEvalAlign(const EvalAlignArgs &args)
{
	Result<Corpus> corpus = Corpus::open(args.corpus);
	if (!corpus)
		return fail(corpus.error());
	const std::vector<std::string> &ids = corpus->info().takes;
	if (ids.empty())
		return fail(args.corpus + ": the corpus has no takes to align");
	std::vector<std::vector<Label>> truth;
	for (const std::string &id : ids) {
		Result<std::vector<Label>> t = readHtkLabels(corpus->takeDir(id) / args.truth);
		if (!t)
			return fail(t.error().withContext("take " + id + ": ground truth"));
		truth.push_back(std::move(*t));
	}

	Result<std::vector<Result<std::vector<Label>>>> run = alignCorpus(
	        args.aligner, *corpus, args.threads, takeProgress("eval align", args.quiet));
	if (!run)
		return fail(run.error());
	const std::vector<Result<std::vector<Label>>> &results = *run;

	std::vector<BoundaryOffset> all;
	std::map<std::string, std::vector<BoundaryOffset>> byClass;
	nlohmann::json perTake = nlohmann::json::object();
	nlohmann::json failures = nlohmann::json::array();
	int aligned = 0, samePhones = 0, truthPhones = 0, matchedPhones = 0;
	int truthPauses = 0, alignedPauses = 0;
	for (size_t i = 0; i < ids.size(); ++i) {
		if (!results[i]) {
			failures.push_back(results[i].error().message());
			continue;
		}
		++aligned;
		const BoundaryComparison c = compareBoundaries(truth[i], *results[i]);
		truthPauses += innerPauses(truth[i]);
		alignedPauses += innerPauses(*results[i]);
		samePhones += c.samePhones;
		truthPhones += c.truthPhones;
		matchedPhones += c.matchedPhones;
		for (const BoundaryOffset &o : c.offsets) {
			Result<Phone> p = phoneFromName(o.phone);
			byClass[p ? std::string(phoneClassName(phoneClass(*p))) : "unknown"]
			        .push_back(o);
		}
		all.insert(all.end(), c.offsets.begin(), c.offsets.end());
		nlohmann::json t = statsJson(boundaryStats(c.offsets));
		t["same_phones"] = c.samePhones;
		perTake[ids[i]] = t;
	}
	const BoundaryStats s = boundaryStats(all);
	nlohmann::json j = statsJson(s);
	j["corpus"] = args.corpus;
	j["takes"] = ids.size();
	j["takes_aligned"] = aligned;
	j["takes_same_phones"] = samePhones;
	j["truth_phones"] = truthPhones;
	j["matched_phones"] = matchedPhones;
	j["truth_inner_pauses"] = truthPauses;
	j["aligned_inner_pauses"] = alignedPauses;
	j["boundary_shift_ms"] = args.aligner.boundaryShiftMs;
	j["pause_penalty_nats"] = args.aligner.pausePenaltyNats;
	j["failures"] = failures;
	nlohmann::json classes = nlohmann::json::object();
	for (const auto &[name, offsets] : byClass)
		classes[name] = statsJson(boundaryStats(offsets));
	j["by_class"] = classes;
	j["per_take"] = perTake;
	if (!args.json.empty()) {
		Status w = writeFileAtomic(args.json, j.dump(2) + "\n");
		if (!w)
			return fail(w.error());
	}
	std::printf("eval align: %d of %zu takes aligned (%d with the true phone sequence); "
	            "%zu boundaries: mean %.1f ms, median %.1f ms, %.1f%% within 20 ms, %.1f%% "
	            "within 50 ms, bias %+.1f ms\n",
	            aligned, ids.size(), samePhones, s.count, s.meanMs, s.medianMs,
	            100 * s.within20, 100 * s.within50, s.biasMs);
	for (const nlohmann::json &f : failures)
		std::fprintf(stderr, "talkinghead: %s\n", f.get<std::string>().c_str());
	return failures.empty() ? kExitOk : kExitFailure;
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
