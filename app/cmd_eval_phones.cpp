// talkinghead eval phones: the streaming phone recogniser against a corpus's
// own phone labels (or, with --list, recordings of real speech against their
// transcripts' forced alignment), with how far behind the audio its
// hypothesis settles.

#include <cstdio>

#include <nlohmann/json.hpp>

#include "app/cli.h"
#include "capture/corpus_layout.h"
#include "synth/speech/recognition_evaluation.h"

namespace th::cli {

namespace {

struct EvalPhonesArgs {
	std::string corpus, list, json;
	std::string truth = corpus_file::kPhones;
	RecognitionOptions options;
	ForcedAlignerOptions aligner;
	bool quiet = false;
};

int runEvalPhones(const EvalPhonesArgs &args)
{
	Result<RecognitionEvaluation> e = Error(ErrorCode::InvalidArgument, "");
	if (!args.list.empty()) {
		Result<std::vector<TakeListEntry>> list = readTakeList(args.list);
		if (!list)
			return fail(list.error());
		e = evaluateRecognitionOfRecordings(*list, args.aligner, args.options,
		                                    takeProgress("eval phones", args.quiet));
	} else {
		Result<Corpus> corpus = Corpus::open(args.corpus);
		if (!corpus)
			return fail(corpus.error());
		e = evaluateRecognition(*corpus, args.truth, args.options,
		                        takeProgress("eval phones", args.quiet));
	}
	if (!e)
		return fail(e.error());
	for (const std::string &why : e->skipped)
		std::fprintf(stderr, "eval phones: set aside %s\n", why.c_str());
	const BoundaryStats &b = e->boundaries;
	const double rtf = e->audioSeconds > 0 ? e->decodeSeconds / e->audioSeconds : 0;
	nlohmann::json j = {
		{ args.list.empty() ? "corpus" : "list",
		  args.list.empty() ? args.corpus : args.list },
		{ "truth", args.list.empty() ? args.truth : "the transcripts, force-aligned" },
		{ "acoustic_model", args.options.recognizer.modelDir.string() },
		{ "takes", e->takes },
		{ "skipped", e->skipped },
		{ "truth_phones", e->truthPhones },
		{ "recognised_phones", e->recognisedPhones },
		{ "edits", e->edits },
		{ "phone_error_rate", e->phoneErrorRate() },
		{ "matched_phones", e->matchedPhones },
		{ "boundary_mean_ms", b.meanMs },
		{ "boundary_median_ms", b.medianMs },
		{ "boundary_within_20ms", b.within20 },
		{ "boundary_within_50ms", b.within50 },
		{ "audio_seconds", e->audioSeconds },
		{ "real_time_factor", rtf },
		{ "beam", args.options.recognizer.beam },
		{ "language_weight", args.options.recognizer.languageWeight },
		{ "context_independent", args.options.recognizer.contextIndependent }
	};
	nlohmann::json stability = nlohmann::json::object();
	std::string lags;
	for (const auto &[lag, share] : e->stability) {
		stability[std::to_string(lag)] = share;
		char buf[48];
		std::snprintf(buf, sizeof buf, "%s%d ms %.3f", lags.empty() ? "" : ", ", lag,
		              share);
		lags += buf;
	}
	j["stability_by_lag_ms"] = stability;
	if (!args.json.empty()) {
		Status w = writeFileAtomic(args.json, j.dump(2) + "\n");
		if (!w)
			return fail(w.error());
	}
	std::printf("eval phones: %zu %s, %d true phones, %d recognised: phone error rate %.3f; "
	            "%d matched, boundaries mean %.1f ms, median %.1f ms, %.1f%% within 20 ms; "
	            "real-time factor %.2f\n",
	            e->takes, args.list.empty() ? "takes" : "recordings", e->truthPhones,
	            e->recognisedPhones, e->phoneErrorRate(), e->matchedPhones, b.meanMs,
	            b.medianMs, 100 * b.within20, rtf);
	std::printf("eval phones: the partial hypothesis agrees with the final one, by lag: %s\n",
	            lags.c_str());
	return kExitOk;
}

} // namespace

void addEvalPhonesCommand(CLI::App &eval, int &exitCode)
{
	auto args = std::make_shared<EvalPhonesArgs>();
	CLI::App *cmd = addCommand(
	        eval, "phones", "Measure the streaming phone recogniser against each take's labels",
	        "Feed every take's audio to the phone recogniser (pocketsphinx's phone loop with\n"
	        "the en-us phone language model) in blocks, as a microphone would, and compare\n"
	        "its final phones with the take's label file: the phone error rate (edits over\n"
	        "true phones, silence left out) and the boundary error of the phones it got\n"
	        "right; then, by lag, the share of 10 ms frames whose phone the partial\n"
	        "hypothesis that long after already had right. --list FILE scores recordings\n"
	        "of any speech instead (a WAV and its transcript a line), against the\n"
	        "transcript force-aligned as align would label it. Prints a summary; --json\n"
	        "writes the figures.");
	CLI::Option *corpus =
	        cmd->add_option("--corpus", args->corpus, "Corpus with ground-truth labels");
	cmd->add_option("--list", args->list,
	                "Recordings instead (WAV), one PATH<TAB>TRANSCRIPT a line as corpus add "
	                "--list reads them; the truth is each transcript force-aligned")
	        ->excludes(corpus);
	addAlignerOptions(*cmd, args->aligner);
	cmd->add_option("--truth", args->truth, "Ground-truth label file in each take folder")
	        ->capture_default_str();
	cmd->add_option("--json", args->json, "Write the figures here");
	PhoneRecognizerOptions &r = args->options.recognizer;
	cmd->add_option("--acoustic-model", r.modelDir,
	                "The pocketsphinx acoustic model folder (default: Debian's en-us; "
	                "`talkinghead adapt-recogniser` makes one adapted to the speaker)")
	        ->capture_default_str();
	cmd->add_option("--beam", r.beam, "Decoder beam (and phone beam)")->capture_default_str();
	cmd->add_option("--language-weight", r.languageWeight, "Weight of the phone language model")
	        ->capture_default_str();
	cmd->add_option("--phone-lm", r.phoneLm,
	                "The phone language model (ARPA or pocketsphinx binary; default: "
	                "pocketsphinx's en-us-phone.lm.bin)");
	cmd->add_flag("--triphones{false}", r.contextIndependent,
	              "Score the phone loop with triphones, not the context-independent phones");
	cmd->add_option("--block-ms", args->options.blockMs, "Audio fed at a time")
	        ->capture_default_str();
	cmd->add_flag("-q,--quiet", args->quiet, "No progress on stderr");
	cmd->callback([args, cmd, &exitCode] {
		if (args->corpus.empty() == args->list.empty()) {
			exitCode =
			        fail("eval phones: give --corpus DIR or --list FILE", kExitUsage);
			return;
		}
		if (!args->list.empty() && cmd->count("--truth") > 0) {
			exitCode = fail(
			        "eval phones: --truth goes with --corpus (a list's truth is its "
			        "transcripts, force-aligned)",
			        kExitUsage);
			return;
		}
		args->options.recognizer.pbeam = args->options.recognizer.beam;
		exitCode = runEvalPhones(*args);
	});
}

} // namespace th::cli
