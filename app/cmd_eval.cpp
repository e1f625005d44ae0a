// talkinghead eval track: the tracker's accuracy against ground truth.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <tuple>

#include <nlohmann/json.hpp>

#include "app/cli.h"
#include "capture/corpus.h"
#include "capture/corpus_layout.h"
#include "capture/source_factory.h"
#include "platform/landmarks_csv.h"
#include "platform/pts.h"
#include "tracking/annotated_frames.h"
#include "tracking/corpus_tracking.h"
#include "tracking/frame_selection.h"
#include "tracking/tracking_evaluation.h"
#include "tracking/training_set.h"

namespace th::cli {

namespace {

struct EvalTrackArgs {
	std::string video, truth, corpus, json, modelOut, trainRange, scoreRange;
	std::string trainTakes, scoreTakes;
	std::vector<double> trainAt;
	std::vector<std::string> add;
	std::string algorithm = "map-project-out";
	double shapePrior = kShapePriorWeight;
	bool predictorRestart = false;
	double truthScale = 1;
	std::vector<int> iod{ 36, 45 };
	int trainCount = 30;
	int holdout = 2;
	FaceModelOptions options;
};

// "A-B" (0 <= A <= B) as two frame numbers (or whatever `what` names).
Result<std::array<int64_t, 2>> frameRange(const std::string &option, const std::string &text,
                                          const char *what = "frame numbers")
{
	long long a = -1, b = -1;
	char tail = 0;
	if (std::sscanf(text.c_str(), "%lld-%lld%c", &a, &b, &tail) != 2 || a < 0 || b < a)
		return Error{ ErrorCode::InvalidArgument,
			      option + " wants FIRST-LAST " + what + ", got \"" + text + "\"" };
	return std::array<int64_t, 2>{ a, b };
}

nlohmann::json calibrationJson(const ConfidenceCalibration &c)
{
	return { { "threshold", c.threshold },
		 { "pearson_r", c.pearson },
		 { "spearman_r", c.spearman },
		 { "accepted", c.accepted },
		 { "rejected", c.rejected },
		 { "accepted_mean_error", c.acceptedMean },
		 { "accepted_max_error", c.acceptedMax },
		 { "rejected_mean_error", c.rejectedMean } };
}

Status writeJson(const std::string &path, const nlohmann::json &j)
{
	if (path.empty()) {
		std::printf("%s\n", j.dump(2).c_str());
		return {};
	}
	return writeFileAtomic(path, j.dump(2) + "\n");
}

// An annotated video: pick the training frames among the annotated ones as
// `label` would (covering the appearance range), train, track the whole video
// from frame 0 and score the annotated frames that were not trained on.
int runVideo(const EvalTrackArgs &args)
{
	Result<AnnotatedFrames> truth = readAnnotatedFrames(args.truth, args.truthScale);
	if (!truth)
		return fail(truth.error());
	const int points = static_cast<int>(truth->begin()->second.size() / 2);
	for (int p : args.iod)
		if (p < 0 || p >= points)
			return fail("--iod names point " + std::to_string(p) + " of " +
			                    std::to_string(points),
			            kExitUsage);
	VideoEvaluationOptions options;
	options.trainCount = args.trainCount;
	options.add.assign(args.add.begin(), args.add.end());
	options.addScale = args.truthScale;
	Result<FittingAlgorithmKind> algorithm = fittingAlgorithmKind(args.algorithm);
	if (!algorithm)
		return fail(algorithm.error().message(), kExitUsage);
	options.tracker.algorithm = *algorithm;
	options.tracker.shapePrior = args.shapePrior;
	options.tracker.predictorRestart = args.predictorRestart;
	if (!args.trainRange.empty()) {
		Result<std::array<int64_t, 2>> r = frameRange("--train-range", args.trainRange);
		if (!r)
			return fail(r.error().message(), kExitUsage);
		options.trainFrames = evenlySpacedFrames((*r)[0], (*r)[1], args.trainCount);
	}
	if (!args.scoreRange.empty()) {
		Result<std::array<int64_t, 2>> r = frameRange("--score-range", args.scoreRange);
		if (!r)
			return fail(r.error().message(), kExitUsage);
		options.scoreFrom = (*r)[0];
		options.scoreTo = (*r)[1];
	}
	options.iod = { args.iod[0], args.iod[1] };
	options.model = args.options;
	Result<VideoEvaluation> e = evaluateVideoTracking(args.video, *truth, options);
	if (!e)
		return fail(e.error());
	if (!args.modelOut.empty())
		if (Status s = e->model.save(args.modelOut); !s)
			return fail(s.error());

	const TrackStats &stats = e->stats;
	const ErrorStats &err = e->errors;
	nlohmann::json j;
	j["video"] = args.video;
	j["frames_tracked"] = stats.frames;
	j["frames_evaluated"] = err.errors.size();
	j["training_frames"] = std::vector<int64_t>(e->training.begin(), e->training.end());
	j["mean_error_iod"] = err.mean();
	j["median_error_iod"] = err.quantile(0.5);
	j["p95_error_iod"] = err.quantile(0.95);
	j["max_error_iod"] = err.max();
	j["share_above_0.05"] = err.shareAbove(0.05);
	j["scored_frames"] = { e->scoredFrames.front(), e->scoredFrames.back() };
	j["confidence"] = calibrationJson(e->calibration);
	j["shape_reach_mean_iod"] = e->reach.mean();
	j["shape_reach_max_iod"] = e->reach.max();
	j["constant_offset"] = { { "mean_iod", e->offset.mean },
		                 { "error_without_iod", e->offset.errorWithout },
		                 { "shape_reach_mean_iod", e->reachOffset.mean },
		                 { "shape_reach_error_without_iod", e->reachOffset.errorWithout } };
	j["reinitialised"] = stats.reinitialised;
	j["detected"] = stats.detected;
	j["low_confidence"] = stats.lowConfidence;
	j["ms_per_frame"] = 1000 * stats.seconds / static_cast<double>(stats.frames);
	j["iterations_per_frame"] =
	        static_cast<double>(stats.iterations) / static_cast<double>(stats.frames);
	if (Status s = writeJson(args.json, j); !s)
		return fail(s.error());
	std::fprintf(stderr,
	             "eval track: mean error %.4f IOD over %zu frames (%lld-%lld), %.2f%% above "
	             "0.05, worst %.4f\n",
	             err.mean(), err.errors.size(), static_cast<long long>(e->scoredFrames.front()),
	             static_cast<long long>(e->scoredFrames.back()), 100 * err.shareAbove(0.05),
	             err.max());
	const ConfidenceCalibration &c = e->calibration;
	std::fprintf(stderr,
	             "eval track: confidence against error r %.3f (rank %.3f); %zu frames at or "
	             "above %.2f, mean error %.4f, worst %.4f; %zu below, mean %.4f\n",
	             c.pearson, c.spearman, c.accepted, c.threshold, c.acceptedMean, c.acceptedMax,
	             c.rejected, c.rejectedMean);
	std::fprintf(stderr,
	             "eval track: the fitter's shape model reaches the annotations to %.4f IOD "
	             "(worst %.4f): "
	             "about the least error any fitter on this model can have\n",
	             e->reach.mean(), e->reach.max());
	std::fprintf(stderr,
	             "eval track: each point's constant offset over the scored frames averages "
	             "%.4f IOD (the reach's %.4f); taken away, the error would be %.4f (the "
	             "reach's %.4f)\n",
	             e->offset.mean, e->reachOffset.mean, e->offset.errorWithout,
	             e->reachOffset.errorWithout);
	return kExitOk;
}

// A corpus with ground-truth landmarks: train on frames of all but the last
// `holdout` takes, track the held-out takes, report pixel errors.
int runCorpus(const EvalTrackArgs &args)
{
	Result<Corpus> corpus = Corpus::open(args.corpus);
	if (!corpus)
		return fail(corpus.error());
	if (args.holdout < 1 || static_cast<size_t>(args.holdout) >= corpus->info().takes.size())
		return fail("--holdout must leave at least one take for training", kExitUsage);
	if (args.algorithm != "map-project-out" || args.shapePrior != kShapePriorWeight ||
	    args.predictorRestart)
		return fail("--algorithm, --shape-prior and --predictor-restart go with --video; "
		            "--corpus tracks with the defaults",
		            kExitUsage);
	CorpusEvaluationOptions options;
	options.trainCount = args.trainCount;
	options.holdout = args.holdout;
	options.model = args.options;
	options.trainAt = args.trainAt;
	for (auto [text, range, option] :
	     { std::tuple{ &args.trainTakes, &options.trainTakes, "--train-takes" },
	       std::tuple{ &args.scoreTakes, &options.scoreTakes, "--score-takes" } }) {
		if (text->empty())
			continue;
		Result<std::array<int64_t, 2>> r =
		        frameRange(option, *text, "take positions (1-based)");
		if (!r)
			return fail(r.error().message(), kExitUsage);
		if ((*r)[0] < 1 || (*r)[1] > 100000)
			return fail(std::string(option) + " counts takes from 1, got \"" + *text +
			                    "\"",
			            kExitUsage);
		*range = { static_cast<int>((*r)[0]), static_cast<int>((*r)[1]) };
	}
	Result<CorpusEvaluation> e = evaluateCorpusTracking(args.corpus, options);
	if (!e)
		return fail(e.error());
	if (!args.modelOut.empty())
		if (Status s = e->model.save(args.modelOut); !s)
			return fail(s.error());
	nlohmann::json perTake = nlohmann::json::object();
	for (const auto &[id, take] : e->perTake)
		perTake[id] = { { "mean_px", take.mean() }, { "max_px", take.max() } };
	const ErrorStats &err = e->errors;
	nlohmann::json j;
	j["corpus"] = args.corpus;
	j["training_frames"] = e->trainingFrames;
	j["held_out"] = perTake;
	j["frames_evaluated"] = err.errors.size();
	j["mean_error_px"] = err.mean();
	j["max_frame_error_px"] = err.max();
	j["share_above_2px"] = err.shareAbove(2.0);
	const WorstPoint &w = e->worstPoint;
	j["max_point_error_px"] = w.error;
	j["worst_point"] = { { "take", w.take }, { "frame", w.frame }, { "point", w.point } };
	const WorstPoint &rw = e->reachWorstPoint;
	j["shape_reach_mean_px"] = e->reach.mean();
	j["shape_reach_max_point_px"] = rw.error;
	j["shape_reach_worst_point"] = { { "take", rw.take },
		                         { "frame", rw.frame },
		                         { "point", rw.point } };
	j["reinitialised"] = e->stats.reinitialised;
	j["ms_per_frame"] = 1000 * e->stats.seconds /
	                    static_cast<double>(std::max<int64_t>(1, e->stats.frames));
	if (Status s = writeJson(args.json, j); !s)
		return fail(s.error());
	std::fprintf(stderr,
	             "eval track: mean error %.3f px over %zu frames, worst frame %.3f px, "
	             "worst point %.3f px (take %s, frame %lld, point %d)\n",
	             err.mean(), err.errors.size(), err.max(), w.error, w.take.c_str(),
	             static_cast<long long>(w.frame), w.point);
	std::fprintf(stderr,
	             "eval track: the fitter's shape model reaches the landmarks to %.3f px, worst "
	             "point "
	             "%.3f px (take %s, frame %lld, point %d)\n",
	             e->reach.mean(), rw.error, rw.take.c_str(), static_cast<long long>(rw.frame),
	             rw.point);
	return kExitOk;
}

} // namespace

void addEvalCommand(CLI::App &app, int &exitCode)
{
	CLI::App *eval = app.add_subcommand("eval", "Measure the system against ground truth");
	eval->require_subcommand(1);
	auto args = std::make_shared<EvalTrackArgs>();
	CLI::App *cmd = addCommand(
	        *eval, "track", "Measure the tracker against ground-truth landmarks",
	        "Train on at most --train-count ground-truth frames and score the tracker on the "
	        "rest.\n"
	        "With --video and --truth (a folder of .pts files whose names end in the frame\n"
	        "number): training frames are picked among the annotated ones as `label` picks "
	        "them,\n"
	        "the whole video is tracked from frame 0 with automatic initialisation, and the "
	        "error\n"
	        "is the mean point-to-point distance over the inter-ocular distance (--iod) on "
	        "the\n"
	        "annotated frames not trained on. With --corpus: trains on frames of all but the "
	        "last\n"
	        "--holdout takes (or as --train-takes, --train-at and --score-takes say) and\n"
	        "reports pixel errors on the scored takes: per frame, and the worst single "
	        "point.");
	cmd->add_option("--video", args->video, "Annotated video");
	cmd->add_option("--truth", args->truth, "Folder of .pts ground truth for --video");
	cmd->add_option("--truth-scale", args->truthScale, "Multiply .pts coordinates")
	        ->capture_default_str();
	cmd->add_option("--iod", args->iod,
	                "The two points (0-based) whose distance normalises errors")
	        ->expected(2)
	        ->delimiter(',')
	        ->capture_default_str();
	cmd->add_option("--train-range", args->trainRange,
	                "Train on --train-count frames spread evenly over FIRST-LAST (default: "
	                "chosen among all annotated frames to cover the appearance)");
	cmd->add_option("--score-range", args->scoreRange,
	                "Score only the annotated frames in FIRST-LAST");
	cmd->add_option("--add", args->add,
	                "With --video: also train on a labelling folder's frames (label's "
	                "output, .pts scaled by --truth-scale), not scored; repeatable");
	addFitterOptions(*cmd, args->algorithm, args->shapePrior);
	cmd->add_flag("--predictor-restart", args->predictorRestart,
	              "With --video: restart a lost fit from dlib's landmark predictor too (its "
	              "points mapped to the model's markup on the training frames)");
	cmd->add_option("--corpus", args->corpus, "Corpus with landmarks.csv ground truth");
	cmd->add_option("--holdout", args->holdout, "Takes held out (the corpus's last)")
	        ->capture_default_str();
	cmd->add_option("--train-takes", args->trainTakes,
	                "With --corpus: train on the takes at positions FIRST-LAST (1-based; "
	                "default: all but the scored ones)");
	cmd->add_option("--train-at", args->trainAt,
	                "With --corpus: train on the frames at these fractions of each training "
	                "take, e.g. 0.25,0.75 (default: --train-count frames picked to cover "
	                "the shapes)")
	        ->delimiter(',');
	cmd->add_option("--score-takes", args->scoreTakes,
	                "With --corpus: track and score the takes at positions FIRST-LAST "
	                "(default: the last --holdout)");
	cmd->add_option("--train-count", args->trainCount, "Training frames")
	        ->capture_default_str()
	        ->check(CLI::Range(3, 1000));
	cmd->add_option("--json", args->json, "Write the figures here (default: stdout)");
	cmd->add_option("--model-out", args->modelOut, "Also save the trained model");
	addModelOptions(*cmd, args->options);
	cmd->callback([args, &exitCode] {
		if (!args->video.empty() && !args->truth.empty())
			exitCode = runVideo(*args);
		else if (!args->corpus.empty())
			exitCode = runCorpus(*args);
		else
			exitCode = fail("eval track needs --video and --truth, or --corpus",
			                kExitUsage);
	});
	addEvalAlignCommand(*eval, exitCode);
	addEvalPhonesCommand(*eval, exitCode);
	addEvalLiveSpeechCommand(*eval, exitCode);
	addEvalSynthCommand(*eval, exitCode);
}

} // namespace th::cli
