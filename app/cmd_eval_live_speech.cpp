// talkinghead eval live-speech: the speech-driven avatar measured on held-out
// takes (synth/live_speech_evaluation.h), as JSON and a table.

#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "app/cli.h"
#include "capture/corpus.h"
#include "synth/live_speech_evaluation.h"

namespace th::cli {

namespace {

struct EvalLiveSpeechArgs {
	std::string corpus, model, json;
	LiveSpeechEvaluationOptions options;
	bool quiet = false;
};

nlohmann::json figuresJson(const LiveSpeechFigures &f)
{
	nlohmann::json j = { { "system", f.name },
		             { "shape_rmse", f.shapeRmse },
		             { "shape_r", f.shapeR },
		             { "appearance_rmse", f.appearanceRmse },
		             { "appearance_r", f.appearanceR } };
	if (f.lagMs >= 0) {
		j["lag_ms"] = f.lagMs;
		j["reselections_per_second"] = f.reselectionsPerSecond;
	}
	return j;
}

void printRow(const LiveSpeechFigures &f, double offlineR)
{
	char lag[16] = "";
	if (f.lagMs >= 0)
		std::snprintf(lag, sizeof lag, " %d ms", f.lagMs);
	char name[64];
	std::snprintf(name, sizeof name, "%s%s", f.name.c_str(), lag);
	std::printf("  %-40s %8.3f %8.3f %8.2f %8.3f %8.3f\n", name, f.shapeRmse, f.shapeR,
	            offlineR != 0 ? f.shapeR / offlineR : 0.0, f.appearanceRmse, f.appearanceR);
}

int runEvalLiveSpeech(const EvalLiveSpeechArgs &args)
{
	Result<Corpus> corpus = Corpus::open(args.corpus);
	if (!corpus)
		return fail(corpus.error());
	Result<FaceModel> model = FaceModel::load(args.model);
	if (!model)
		return fail(model.error());
	Result<LiveSpeechEvaluation> e = evaluateLiveSpeech(
	        *corpus, *model, args.options, takeProgress("eval live-speech", args.quiet));
	if (!e)
		return fail(e.error());
	const BoundaryStats &b = e->boundaries;
	nlohmann::json j = {
		{ "corpus", args.corpus },
		{ "model", args.model },
		{ "labels", args.options.codebook.labelsName },
		{ "truth", args.options.truthName },
		{ "held_out", e->heldOut },
		{ "codebook_takes", e->codebookTakes },
		{ "fps", e->fps },
		{ "shape_params_averaged", e->shapeParamsAveraged },
		{ "recogniser",
		  { { "truth_phones", e->truthPhones },
		    { "edits", e->edits },
		    { "phone_error_rate", e->phoneErrorRate() },
		    { "matched_phones", e->matchedPhones },
		    { "boundary_mean_ms", b.meanMs },
		    { "boundary_median_ms", b.medianMs },
		    { "real_time_factor",
		      e->audioSeconds > 0 ? e->recogniserSeconds / e->audioSeconds : 0 },
		    { "adapted", args.options.adaptRecogniser },
		    { "acoustic_model", args.options.adaptRecogniser
		                                ? args.options.adaptation.baseModel.string() +
		                                          ", adapted to the codebook's takes"
		                                : args.options.recognizer.modelDir.string() } } },
		{ "synthesis_real_time_factor",
		  e->audioSeconds > 0 ? e->synthesisSeconds / e->audioSeconds : 0 },
		{ "audio_seconds", e->audioSeconds },
		{ "offline", figuresJson(e->offline) },
		{ "offline_recognised", figuresJson(e->offlineRecognised) },
		{ "phone_mean_recognised", figuresJson(e->phoneMeanRecognised) },
	};
	if (args.options.adaptRecogniser)
		j["recogniser"]["adaptation_takes"] = e->adaptationTakes;
	nlohmann::json lags = nlohmann::json::array();
	for (const LiveSpeechFigures &f : e->incremental)
		lags.push_back(figuresJson(f));
	j["live"] = lags;
	if (!args.json.empty()) {
		Status w = writeFileAtomic(args.json, j.dump(2) + "\n");
		if (!w)
			return fail(w.error());
	}
	std::printf("eval live-speech: %zu held-out takes, codebook of %zu; recogniser%s: phone "
	            "error rate %.3f, boundaries median %.1f ms\n",
	            e->heldOut.size(), e->codebookTakes,
	            args.options.adaptRecogniser ? " (adapted to the codebook's takes)" : "",
	            e->phoneErrorRate(), b.medianMs);
	std::printf("  %-40s %8s %8s %8s %8s %8s\n", "system (first 3 parameters)", "shape rmse",
	            "shape r", "r/offline", "app rmse", "app r");
	const double r0 = e->offline.shapeR;
	printRow(e->offline, r0);
	printRow(e->offlineRecognised, r0);
	printRow(e->phoneMeanRecognised, r0);
	for (const LiveSpeechFigures &f : e->incremental)
		printRow(f, r0);
	return kExitOk;
}

} // namespace

void addEvalLiveSpeechCommand(CLI::App &eval, int &exitCode)
{
	auto args = std::make_shared<EvalLiveSpeechArgs>();
	CLI::App *cmd = addCommand(
	        eval, "live-speech", "Measure the speech-driven avatar against held-out takes",
	        "Hold out --holdout takes (as eval synth), build the codebook from the rest, and\n"
	        "feed every held-out take's audio to the streaming phone recogniser in blocks, as\n"
	        "a microphone would. Its partial hypotheses drive the incremental synthesiser at\n"
	        "each --lags value; the frames it emits are compared with the take's tracked\n"
	        "trajectory (RMSE in standard deviations, Pearson r; the first three shape and\n"
	        "appearance parameters). Beside them: offline synthesis from the take's labels\n"
	        "(the upper bound), offline synthesis from the recogniser's final phones, and\n"
	        "the phone-mean baseline on them; and the recogniser's phone error rate and\n"
	        "boundary error against --truth.");
	cmd->add_option("--corpus", args->corpus, "Tracked, labelled corpus with audio")
	        ->required();
	cmd->add_option("--model", args->model, "Face model the corpus was tracked with")
	        ->required();
	cmd->add_option("--holdout", args->options.holdout, "Takes held out of the codebook")
	        ->capture_default_str();
	cmd->add_option("--holdout-shift", args->options.holdoutShift,
	                "Move the held-out takes on by this many (another test set)")
	        ->capture_default_str()
	        ->check(CLI::NonNegativeNumber);
	cmd->add_option("--lags", args->options.lagsMs, "Look-ahead lags to measure, ms")
	        ->delimiter(',')
	        ->capture_default_str();
	cmd->add_option("--json", args->json, "Write the figures here");
	addSynthesisOptions(*cmd, args->options.synthesis);
	cmd->add_option("--labels", args->options.codebook.labelsName,
	                "Label file of each take the codebook is built from")
	        ->capture_default_str();
	cmd->add_option("--truth", args->options.truthName,
	                "True phones of each take, for the recogniser's figures")
	        ->capture_default_str();
	cmd->add_option("--params", args->options.codebook.paramsName,
	                "Trajectory file of each take")
	        ->capture_default_str();
	cmd->add_option("--phone-lm", args->options.recognizer.phoneLm,
	                "The recogniser's phone language model (ARPA or pocketsphinx binary; "
	                "default: pocketsphinx's en-us-phone.lm.bin)");
	cmd->add_option(
	           "--acoustic-model", args->options.recognizer.modelDir,
	           "The recogniser's pocketsphinx acoustic model folder (default: Debian's "
	           "en-us; `talkinghead adapt-recogniser` makes one adapted to the speaker from "
	           "the codebook's takes)")
	        ->capture_default_str();
	cmd->add_flag("--adapt-recogniser", args->options.adaptRecogniser,
	              "Adapt the recogniser to the codebook's takes first (as adapt-recogniser "
	              "does), never hearing the held-out ones");
	cmd->add_flag("-q,--quiet", args->quiet, "No progress on stderr");
	cmd->callback([args, &exitCode] {
		// --acoustic-model is then the model adapted.
		args->options.adaptation.baseModel = args->options.recognizer.modelDir;
		exitCode = runEvalLiveSpeech(*args);
	});
}

} // namespace th::cli
