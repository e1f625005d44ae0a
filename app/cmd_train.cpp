// talkinghead train: build the person-specific face model (Section 3).

#include <cstdio>

#include "app/cli.h"
#include "capture/corpus.h"
#include "capture/corpus_layout.h"
#include "tracking/training_set.h"

namespace th::cli {

namespace {

struct TrainArgs {
	std::string images, landmarks, corpus, frames, out;
	std::vector<std::string> add;
	int count = 30;
	double landmarkScale = 1;
	FaceModelOptions options;
	bool detector = true;
	bool predictorMapping = false;
};

int runTrain(TrainArgs &args)
{
	// Every file training reads: the model must replace none of them.
	std::vector<std::string> inputs{ args.frames };
	auto addFiles = [&](const std::string &dir, bool recursive) {
		if (dir.empty())
			return;
		std::error_code ec;
		if (recursive) {
			for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end;
			     it.increment(ec))
				inputs.push_back(it->path().string());
		} else {
			for (fs::directory_iterator it(dir, ec), end; !ec && it != end;
			     it.increment(ec))
				inputs.push_back(it->path().string());
		}
	};
	addFiles(args.images, false);
	addFiles(args.landmarks, false);
	for (const std::string &dir : args.add)
		addFiles(dir, false);
	if (!args.corpus.empty()) {
		inputs.push_back((fs::path(args.corpus) / corpus_file::kCorpusJson).string());
		addFiles((fs::path(args.corpus) / corpus_file::kTakesDir).string(), true);
	}
	if (int rc = refuseOutputsThatAreInputs({ args.out }, inputs))
		return rc;

	Result<TrainingSet> set = Error{ ErrorCode::InvalidArgument, "" };
	if (!args.corpus.empty()) {
		Result<std::vector<TakeFrame>> frames = Error{ ErrorCode::InvalidArgument, "" };
		if (!args.frames.empty()) {
			frames = parseFrameList(args.frames);
		} else {
			Result<Corpus> corpus = Corpus::open(args.corpus);
			if (!corpus)
				return fail(corpus.error());
			frames = pickCorpusFrames(args.corpus, corpus->info().takes, args.count);
		}
		if (!frames)
			return fail(frames.error());
		set = loadCorpusFrames(args.corpus, *frames);
	} else if (!args.images.empty() && !args.landmarks.empty()) {
		set = loadImageFolder(args.images, args.landmarks, args.landmarkScale);
	} else {
		return fail("train needs --images and --landmarks, or --corpus", kExitUsage);
	}
	if (!set)
		return fail(set.error());
	for (const std::string &dir : args.add)
		if (Status a = addLabellingFolder(*set, dir); !a)
			return fail(a.error());

	Result<FaceModel> model =
	        trainFaceModel(*set, args.options, args.detector, args.predictorMapping);
	if (!model)
		return fail(model.error());
	Status s = model->save(args.out);
	if (!s)
		return fail(s.error());
	std::printf("face model %s: %zu training frames, %d points, %d shape modes (%d for the "
	            "fitter's prior), %d appearance modes (%d RGB pixels), %zu fitting levels, "
	            "detector prior %s%s\n",
	            args.out.c_str(), set->images.size(), model->shape().numPoints(),
	            model->shape().numParams(), model->priorShape().numParams(),
	            model->appearance().numParams(), model->warp().numPixels(),
	            model->fitLevels().size(), model->boxPrior() ? "learned" : "absent (mean pose)",
	            model->predictorMapping() ? ", predictor mapping learned" : "");
	return kExitOk;
}

} // namespace

void addModelOptions(CLI::App &cmd, FaceModelOptions &o)
{
	cmd.add_option("--shape-variance", o.shape.varianceShare,
	               "Share of shape variance the shape model keeps")
	        ->capture_default_str()
	        ->check(CLI::Range(0.5, 1.0));
	cmd.add_option("--shape-limit", o.shape.limitSds,
	               "How far the fitter lets each shape parameter go, in standard deviations "
	               "of its mode over the training frames")
	        ->capture_default_str()
	        ->check(CLI::Range(0.5, kMaxShapeLimitSds));
	char priorDefault[32];
	std::snprintf(priorDefault, sizeof priorDefault, "%g",
	              o.priorShape ? o.priorShape->varianceShare : 0.0);
	CLI::Option *priorVariance =
	        cmd.add_option_function<double>(
	                   "--prior-shape-variance",
	                   [&o](double share) {
		                   if (o.priorShape)
			                   o.priorShape->varianceShare = share;
	                   },
	                   "Share of shape variance the maximum a posteriori fitter's shape "
	                   "model keeps (map-project-out)")
	                ->default_str(priorDefault)
	                ->check(CLI::Range(0.5, 1.0));
	cmd.add_flag_callback(
	           "--no-prior-shape", [&o] { o.priorShape.reset(); },
	           "No shape model of its own for map-project-out (it then fits with the "
	           "shape model's modes)")
	        ->excludes(priorVariance);
	cmd.add_option("--appearance-variance", o.appearance.varianceShare,
	               "Share of appearance variance the appearance model keeps")
	        ->capture_default_str()
	        ->check(CLI::Range(0.5, 1.0));
	cmd.add_option(
	           "--appearance-scale", o.appearanceScale,
	           "Size of the appearance model's reference frame relative to the mean training "
	           "face (1: the resolution it was captured at)")
	        ->capture_default_str()
	        ->check(CLI::Range(0.2, 8.0));
	cmd.add_option("--fit-appearance-variance", o.fitAppearance.varianceShare,
	               "Share of grey-level variance the fitter's appearance models keep (the "
	               "appearance the fit projects out)")
	        ->capture_default_str()
	        ->check(CLI::Range(0.5, 1.0));
	cmd.add_option("--levels", o.fitLevels, "Pyramid levels of the fitter")
	        ->capture_default_str()
	        ->check(CLI::Range(1, 4));
	cmd.add_option_function<std::string>(
	           "--fit-features",
	           [&o](const std::string &name) { o.fitFeatures.kind = *fitFeatureKind(name); },
	           "What the fitter fits: grey levels (grey) or image gradient orientations "
	           "(igo, two channels)")
	        ->check(CLI::Validator(
	                [](std::string &name) {
		                Result<FitFeatureKind> k = fitFeatureKind(name);
		                return k ? std::string() : k.error().message();
	                },
	                ""))
	        ->type_name("grey|igo")
	        ->default_str("grey");
	cmd.add_option("--igo-epsilon", o.fitFeatures.epsilon,
	               "With --fit-features igo: the gradient (grey levels per pixel) below "
	               "which an orientation fades to zero")
	        ->capture_default_str()
	        ->check(CLI::Range(0.01, 1000.0));
	cmd.add_option("--fit-border", o.fitBorder,
	               "A ring of points outside the face's outline in the fitter's mesh, so that "
	               "it sees the face's edge: each outline point's distance from the centroid "
	               "times this, beyond it (0: none)")
	        ->capture_default_str()
	        ->check(CLI::Range(0.0, 1.0));
	cmd.add_flag("!--no-eye-closure", o.eyeClosureMode,
	             "Do not add the closing of the eyes to the shape modes (it is added when "
	             "the markup has iBUG 68 eyes, since the training frames may show no "
	             "blink)");
}

void addTrainCommand(CLI::App &app, int &exitCode)
{
	auto args = std::make_shared<TrainArgs>();
	CLI::App *cmd = addCommand(
	        app, "train", "Train the shape and appearance models (Section 3)",
	        "Train the face model: independent PCA shape (with its similarity pose) and RGB\n"
	        "appearance models, the fitter's grey models, and the face detector's box prior.\n"
	        "From image and .pts pairs matched by file stem (any landmark count, the same in\n"
	        "every file), or from a corpus's own landmarks (--frames, or --count frames "
	        "picked\n"
	        "to cover the range of shapes).");
	cmd->add_option("--images", args->images, "Folder of training images");
	cmd->add_option("--landmarks", args->landmarks, "Folder of .pts files named as the images");
	cmd->add_option("--landmark-scale", args->landmarkScale,
	                "Multiply .pts coordinates (e.g. 0.5 for labels made at twice the size)")
	        ->capture_default_str();
	cmd->add_option("--corpus", args->corpus, "Train from a corpus's landmarks.csv");
	cmd->add_option("--frames", args->frames,
	                "With --corpus: \"take:frame,...\" or a file of them");
	cmd->add_option("--count", args->count, "With --corpus and no --frames: frames to pick")
	        ->capture_default_str()
	        ->check(CLI::Range(3, 1000));
	cmd->add_option("--add", args->add,
	                "Also train on a labelling folder's labelled frames (label's output, "
	                "e.g. label --from-track: where the model is weakest); repeatable");
	cmd->add_option("--out", args->out, "Model file to write")->required();
	cmd->add_flag("!--no-detector", args->detector,
	              "Do not learn the face detector's box prior");
	cmd->add_flag("--predictor-mapping", args->predictorMapping,
	              "Also map dlib's 68-point landmark predictor to the model's markup, so "
	              "that the tracker can restart lost fits from it (--predictor-restart)");
	addModelOptions(*cmd, args->options);
	cmd->callback([args, &exitCode] { exitCode = runTrain(*args); });
}

} // namespace th::cli
