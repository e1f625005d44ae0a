// talkinghead eval synth: prints what synth/evaluation measures, as JSON and a
// table.

#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "app/cli.h"
#include "capture/corpus.h"
#include "synth/evaluation.h"
#include "tracking/contact_sheet.h"

namespace th::cli {

namespace {

struct EvalSynthArgs {
	std::string corpus, model, json, plot;
	SynthesisEvaluationOptions options;
};

nlohmann::json takeJson(const TakeFigures &f)
{
	return { { "shape_rmse", f.shapeRmse },
		 { "shape_r", f.shapeR },
		 { "appearance_rmse", f.appearanceRmse },
		 { "appearance_r", f.appearanceR },
		 { "landmark_rmse_px", f.landmarkRmsePx } };
}

nlohmann::json closureJson(const LipClosureFigures &f)
{
	return { { "phones", f.phones },
		 { "mean_minimum_aperture_px", f.minimumPx },
		 { "closed_share", f.closedShare } };
}

nlohmann::json optionsJson(const SynthesisOptions &o)
{
	return { { "units", o.units },
		 { "context", o.context },
		 { "smoothing_hz", o.smoothingHz },
		 { "samples_per_frame", o.samplesPerFrame },
		 { "closure_weight", o.closureWeight } };
}

nlohmann::json systemJson(const SystemFigures &f, bool mouth)
{
	nlohmann::json j;
	j["shape_rmse"] = f.shapeRmse;
	j["shape_r"] = f.shapeR;
	j["shape_gv_ratio"] = f.shapeGvRatio;
	j["shape_dtw"] = f.shapeDtw;
	j["appearance_rmse"] = f.appearanceRmse;
	j["appearance_r"] = f.appearanceR;
	j["appearance_gv_ratio"] = f.appearanceGvRatio;
	j["appearance_dtw"] = f.appearanceDtw;
	j["landmark_rmse_px"] = f.landmarkRmsePx;
	j["all_shape_rmse"] = f.allShapeRmse;
	j["all_shape_r"] = f.allShapeR;
	if (mouth) {
		j["mouth_shape_rmse"] = f.mouthShapeRmse;
		j["mouth_shape_r"] = f.mouthShapeR;
		j["bilabial_closure"] = closureJson(f.bilabial);
	}
	j["per_parameter"] = { { "shape_rmse", f.shapeRmsePer },
		               { "shape_r", f.shapeRPer },
		               { "shape_gv_ratio", f.shapeGvRatioPer },
		               { "appearance_rmse", f.appearanceRmsePer },
		               { "appearance_r", f.appearanceRPer },
		               { "appearance_gv_ratio", f.appearanceGvRatioPer } };
	return j;
}

nlohmann::json evaluationJson(const EvalSynthArgs &args, const SynthesisEvaluation &e)
{
	nlohmann::json j;
	j["corpus"] = args.corpus;
	j["model"] = args.model;
	j["held_out"] = e.heldOut;
	j["codebook_takes"] = e.codebookTakes;
	j["codebook_segments"] = e.codebookSegments;
	j["codebook_build_seconds"] = e.codebookBuildSeconds;
	j["options"] = optionsJson(args.options.synthesis);
	j["options"]["fps"] = e.fps;
	j["options"]["labels"] = args.options.codebook.labelsName;
	j["parameters_averaged"] = { { "shape", e.shapeParamsAveraged },
		                     { "appearance", e.appearanceParamsAveraged } };
	j["shape_modes"] = nlohmann::json::array();
	for (const ShapeModeRegion &r : e.shapeModes)
		j["shape_modes"].push_back({ { "mode", r.mode },
		                             { "jaw_mouth", r.jawMouth },
		                             { "eyes", r.eyes },
		                             { "brows_nose", r.browsNose } });
	j["mouth_shape_modes"] = e.mouthShapeModes;
	const bool mouth = !e.mouthShapeModes.empty();
	j["synth"] = systemJson(e.synth, mouth);
	j["phone_mean"] = systemJson(e.phoneMean, mouth);
	j["single_unit"] = systemJson(e.singleUnit, mouth);
	j["variants"] = nlohmann::json::object();
	for (const SynthesisVariant &v : e.variants) {
		j["variants"][v.name] = systemJson(v.figures, mouth);
		j["variants"][v.name]["options"] = optionsJson(v.options);
	}
	if (mouth) {
		j["bilabial_closure"] = { { "closed_below_px", e.closedBelowPx },
			                  { "tracked", closureJson(e.trackedBilabial) } };
		if (e.truthBilabial.phones > 0)
			j["bilabial_closure"]["truth"] = closureJson(e.truthBilabial);
	}
	nlohmann::json perTake = nlohmann::json::object();
	for (const HeldOutTake &t : e.perTake)
		perTake[t.id] = { { "frames", t.frames },
			          { "synth", takeJson(t.synth) },
			          { "phone_mean", takeJson(t.phoneMean) },
			          { "single_unit", takeJson(t.singleUnit) } };
	j["per_take"] = perTake;
	j["synthesis_seconds"] = e.synthesisSeconds;
	j["realtime_factor"] = e.realtimeFactor;
	return j;
}

void printLine(const std::string &name, const SystemFigures &s)
{
	std::fprintf(stderr,
	             "  %-21s shape RMSE %.3f sd  r %.3f  GV %.2f  DTW %.3f | appearance RMSE "
	             "%.3f sd  r %.3f  GV %.2f | landmarks %.2f px\n",
	             name.c_str(), s.shapeRmse, s.shapeR, s.shapeGvRatio, s.shapeDtw,
	             s.appearanceRmse, s.appearanceR, s.appearanceGvRatio, s.landmarkRmsePx);
}

void printClosure(const std::string &name, const LipClosureFigures &c)
{
	std::fprintf(stderr, "  %-21s %zu /p b m/: smallest aperture %.2f px, %.0f%% closed\n",
	             name.c_str(), c.phones, c.minimumPx, 100 * c.closedShare);
}

int runEvalSynth(EvalSynthArgs args)
{
	Result<Corpus> corpus = Corpus::open(args.corpus);
	if (!corpus)
		return fail(corpus.error());
	Result<FaceModel> model = FaceModel::load(args.model);
	if (!model)
		return fail(model.error());
	args.options.plot = !args.plot.empty();
	Result<SynthesisEvaluation> e = evaluateSynthesis(*corpus, *model, args.options);
	if (!e)
		return fail(e.error());
	std::fprintf(stderr, "eval synth: codebook of %zu takes (%zu segments) in %.1f s\n",
	             e->codebookTakes, e->codebookSegments, e->codebookBuildSeconds);
	if (args.options.plot)
		if (Status w = writePng(args.plot, e->figure); !w)
			return fail(w.error());

	const std::string text = evaluationJson(args, *e).dump(2) + "\n";
	if (args.json.empty())
		std::printf("%s", text.c_str());
	else if (Status w = writeFileAtomic(args.json, text); !w)
		return fail(w.error());

	std::fprintf(stderr,
	             "eval synth: %zu held-out takes, first %d shape / %d appearance "
	             "parameters\n",
	             e->heldOut.size(), e->shapeParamsAveraged, e->appearanceParamsAveraged);
	printLine("synth", e->synth);
	printLine("phone_mean", e->phoneMean);
	printLine("single_unit", e->singleUnit);
	for (const SynthesisVariant &v : e->variants)
		printLine(v.name, v.figures);
	if (e->mouthShapeModes.empty())
		return kExitOk;
	std::fprintf(stderr, "  mouth and jaw shape modes only: RMSE sd, r\n");
	auto mouthLine = [](const std::string &name, const SystemFigures &s) {
		std::fprintf(stderr, "  %-21s %.3f  %.3f\n", name.c_str(), s.mouthShapeRmse,
		             s.mouthShapeR);
	};
	mouthLine("synth", e->synth);
	mouthLine("phone_mean", e->phoneMean);
	mouthLine("single_unit", e->singleUnit);
	for (const SynthesisVariant &v : e->variants)
		mouthLine(v.name, v.figures);
	std::fprintf(stderr, "  lips on /p b m/ (closed: under %.2f px, a tenth of the mean):\n",
	             e->closedBelowPx);
	if (e->truthBilabial.phones > 0)
		printClosure("ground truth", e->truthBilabial);
	printClosure("tracked", e->trackedBilabial);
	printClosure("synth", e->synth.bilabial);
	printClosure("phone_mean", e->phoneMean.bilabial);
	printClosure("single_unit", e->singleUnit.bilabial);
	for (const SynthesisVariant &v : e->variants)
		printClosure(v.name, v.figures.bilabial);
	return kExitOk;
}

} // namespace

void addEvalSynthCommand(CLI::App &eval, int &exitCode)
{
	auto args = std::make_shared<EvalSynthArgs>();
	CLI::App *cmd = addCommand(
	        eval, "synth", "Measure synthesis against held-out takes, with two baselines",
	        "Hold out --holdout takes (spread evenly over the corpus), build the codebook "
	        "from\n"
	        "the rest, synthesise every held-out take from its own phone labels and compare "
	        "it\n"
	        "with the take's tracked trajectory: RMSE (in standard deviations of each\n"
	        "parameter over the codebook), Pearson r, global-variance ratio and DTW cost of "
	        "the\n"
	        "first three shape and appearance parameters, and landmark RMSE in pixels (both\n"
	        "under the codebook's mean pose). The same for two baselines: the context-free\n"
	        "phone mean and the single best unit of Eq. (3) without blending or smoothing;\n"
	        "and for the synthesiser with one step changed (one unit with the same "
	        "smoothing,\n"
	        "no smoothing, another sampling before the spline, no closure weight). With the\n"
	        "iBUG 68 markup, how far the lips close on /p b m/, beside the ground truth\n"
	        "(landmarks.csv) and the tracked takes.");
	cmd->add_option("--corpus", args->corpus, "Tracked, labelled corpus")->required();
	cmd->add_option("--model", args->model, "Face model the corpus was tracked with")
	        ->required();
	cmd->add_option("--holdout", args->options.holdout, "Takes held out of the codebook")
	        ->capture_default_str();
	cmd->add_option("--holdout-shift", args->options.holdoutShift,
	                "Move the held-out takes on by this many (another test set, e.g. for "
	                "tuning)")
	        ->capture_default_str()
	        ->check(CLI::NonNegativeNumber);
	cmd->add_option("--json", args->json, "Write the figures here (default: stdout)");
	cmd->add_option("--plot", args->plot, "Figure 1 style PNG of one held-out take");
	cmd->add_option("--plot-take", args->options.plotTake,
	                "The take to plot (default: the first held out)");
	addSynthesisOptions(*cmd, args->options.synthesis);
	cmd->add_option("--labels", args->options.codebook.labelsName, "Label file of each take")
	        ->capture_default_str();
	cmd->add_option("--params", args->options.codebook.paramsName,
	                "Trajectory file of each take")
	        ->capture_default_str();
	cmd->callback([args, &exitCode] { exitCode = runEvalSynth(*args); });
}

} // namespace th::cli
