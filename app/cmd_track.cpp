// talkinghead track: follow the face through every frame and encode it.

#include <cstdio>

#include "app/cli.h"
#include "capture/source_factory.h"
#include "platform/output_set.h"
#include "tracking/contact_sheet.h"
#include "tracking/corpus_tracking.h"

namespace th::cli {

namespace {

struct TrackArgs {
	std::string model, video, out, paramsOut, corpus, sheet;
	int sheetFrames = 24;
	int threads = 0;
	bool quiet = false;
	std::string algorithm = "map-project-out";
	double shapePrior = kShapePriorWeight;
	bool predictorRestart = false;
};

void report(const TrackStats &s)
{
	std::printf(
	        "%lld frames tracked in %.1f s (%.1f frames/s); %lld reinitialised (%lld from the "
	        "detector), %lld below the confidence threshold\n",
	        static_cast<long long>(s.frames), s.seconds,
	        s.seconds > 0 ? static_cast<double>(s.frames) / s.seconds : 0.0,
	        static_cast<long long>(s.reinitialised), static_cast<long long>(s.detected),
	        static_cast<long long>(s.lowConfidence));
}

int runTrack(const TrackArgs &args)
{
	if (int rc = refuseOutputsThatAreInputs({ args.out, args.paramsOut, args.sheet },
	                                        { args.model, args.video }))
		return rc;
	Result<FaceModel> model = FaceModel::load(args.model);
	if (!model)
		return fail(model.error());
	if (!args.corpus.empty()) {
		if (args.algorithm != "map-project-out" || args.shapePrior != kShapePriorWeight ||
		    args.predictorRestart)
			return fail("--algorithm, --shape-prior and --predictor-restart go with "
			            "--video; --corpus "
			            "tracks with the defaults",
			            kExitUsage);
		Result<TrackStats> s = trackCorpus(*model, args.corpus, args.threads,
		                                   takeProgress("track", args.quiet));
		if (!s)
			return fail(s.error());
		report(*s);
		return kExitOk;
	}
	if (args.video.empty() || args.out.empty())
		return fail("track needs --video and --out, or --corpus", kExitUsage);
	TrackerOptions tracker;
	Result<FittingAlgorithmKind> algorithm = fittingAlgorithmKind(args.algorithm);
	if (!algorithm)
		return fail(algorithm.error().message(), kExitUsage);
	tracker.algorithm = *algorithm;
	tracker.shapePrior = args.shapePrior;
	tracker.predictorRestart = args.predictorRestart;
	if (args.predictorRestart && !model->predictorMapping())
		return fail(args.model + ": the model maps no landmark predictor (train it with "
		                         "--predictor-mapping)",
		            kExitUsage);
	LandmarkTable marks;
	FaceTrajectory traj;
	Result<TrackStats> s =
	        trackSource(*model, args.video, marks, args.paramsOut.empty() ? nullptr : &traj,
	                    nullptr, -1, tracker);
	if (!s)
		return fail(s.error());
	// The outputs are committed together: a failure in the last leaves the
	// earlier files of these names as they were.
	OutputSet outputs;
	Result<fs::path> out = outputs.stageFile(args.out);
	if (!out)
		return fail(out.error());
	Status w = writeLandmarksCsv(*out, marks);
	if (w && !args.paramsOut.empty()) {
		Result<fs::path> p = outputs.stageFile(args.paramsOut);
		w = p ? writeFaceTrajectory(*p, traj) : Status(p.error());
	}
	if (w && !args.sheet.empty()) {
		// Every n-th tracked frame, for a person to check the tracking by eye.
		Result<fs::path> p = outputs.stageFile(args.sheet);
		Result<std::vector<SheetTile>> tiles =
		        p ? sampleTrackedTiles(args.video, marks, args.sheetFrames)
		          : Result<std::vector<SheetTile>>(p.error());
		w = tiles ? writePng(*p, composeContactSheet(*tiles, 6)) : Status(tiles.error());
	}
	if (w)
		w = outputs.commit();
	if (!w)
		return fail(outputs.explain(w.error()));
	report(*s);
	return kExitOk;
}

} // namespace

void addFitterOptions(CLI::App &cmd, std::string &algorithm, double &shapePrior)
{
	cmd.add_option("--algorithm", algorithm,
	               "With --video: the fitting algorithm (map-project-out, project-out, "
	               "robust-project-out, alternating)")
	        ->capture_default_str();
	cmd.add_option("--shape-prior", shapePrior,
	               "With map-project-out: the weight of the Gaussian prior on the shape "
	               "parameters, in units of the residual variance on an unseen face (0: "
	               "none)")
	        ->capture_default_str()
	        ->check(CLI::Range(0.0, 1e6));
}

void addTrackCommand(CLI::App &app, int &exitCode)
{
	auto args = std::make_shared<TrackArgs>();
	CLI::App *cmd = addCommand(
	        app, "track", "Track the face in a video, or in every take of a corpus",
	        "Track the face in every frame with the inverse-compositional AAM fitter, each "
	        "frame\n"
	        "starting from the previous fit, and from the face detector on the first frame "
	        "and\n"
	        "whenever the fit is lost. Writes frame,x0,y0,...,confidence per frame (the "
	        "model's\n"
	        "point order, the video's pixels). --corpus tracks every take (one per core) and\n"
	        "stores track.csv and the face-space parameters track.params with each take.");
	cmd->add_option("--model", args->model, "Face model (from train)")->required();
	cmd->add_option("--video", args->video, "Source: a file: or take: URI, or a path");
	cmd->add_option("--out", args->out, "Landmark CSV to write");
	cmd->add_option("--params-out", args->paramsOut, "Also write the face-space trajectory");
	cmd->add_option("--sheet", args->sheet,
	                "With --video: a contact sheet PNG of tracked frames to check by eye");
	cmd->add_option("--sheet-frames", args->sheetFrames, "Frames on the sheet")
	        ->capture_default_str()
	        ->check(CLI::Range(1, 200));
	cmd->add_option("--corpus", args->corpus, "Track every take of this corpus");
	cmd->add_option("--threads", args->threads, "Workers for --corpus (0: every core)")
	        ->capture_default_str()
	        ->check(CLI::NonNegativeNumber);
	cmd->add_flag("-q,--quiet", args->quiet, "No progress on stderr");
	addFitterOptions(*cmd, args->algorithm, args->shapePrior);
	cmd->add_flag("--predictor-restart", args->predictorRestart,
	              "With --video: restart a lost fit from dlib's landmark predictor too (a "
	              "model trained with --predictor-mapping)");
	cmd->callback([args, &exitCode] { exitCode = runTrack(*args); });
}

} // namespace th::cli
