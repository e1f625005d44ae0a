// talkinghead adapt-recogniser: the speech drive's phone recogniser adapted
// to the speaker of a corpus (synth/speech/speaker_adaptation.h).

#include <cstdio>
#include <memory>

#include "app/cli.h"
#include "capture/corpus.h"
#include "capture/take_list.h"
#include "synth/evaluation.h"
#include "synth/speech/speaker_adaptation.h"

namespace th::cli {

namespace {

struct AdaptRecogniserArgs {
	std::string corpus, list, out;
	SpeakerAdaptationOptions options;
	ForcedAlignerOptions aligner;
	int holdout = 0;
	int holdoutShift = 0;
	bool quiet = false;
};

int runAdaptRecogniser(const AdaptRecogniserArgs &args)
{
	Result<SpeakerAdaptation> done = Error(ErrorCode::InvalidArgument, "");
	if (!args.list.empty()) {
		// A voice without a camera: recordings and what is said in each.
		Result<std::vector<TakeListEntry>> list = readTakeList(args.list);
		if (!list)
			return fail(list.error());
		std::vector<std::string> skipped;
		Result<std::vector<AdaptationUtterance>> utterances =
		        alignRecordings(*list, args.aligner, skipped,
		                        takeProgress("adapt-recogniser: align", args.quiet));
		if (!utterances)
			return fail(utterances.error());
		for (const std::string &why : skipped)
			std::fprintf(stderr, "adapt-recogniser: set aside %s\n", why.c_str());
		if (utterances->empty())
			return fail(args.list + ": none of the recordings could be aligned to its "
			                        "transcript");
		std::error_code ec;
		done = adaptAcousticModel(
		        *utterances, args.out, "list " + fs::absolute(args.list, ec).string(),
		        args.options, takeProgress("adapt-recogniser", args.quiet));
	} else {
		Result<Corpus> corpus = Corpus::open(args.corpus);
		if (!corpus)
			return fail(corpus.error());
		std::vector<std::string> takes = corpus->info().takes;
		if (args.holdout > 0) {
			// The takes eval synth and eval live-speech hold out stay unheard.
			Result<HeldOutSplit> split =
			        splitHeldOut(*corpus, args.holdout, args.holdoutShift);
			if (!split)
				return fail(split.error().message(), kExitUsage);
			takes = split->training;
		}
		if (takes.empty())
			return fail(args.corpus + ": the corpus has no takes to adapt to");
		done = adaptAcousticModel(*corpus, takes, args.out, args.options,
		                          takeProgress("adapt-recogniser", args.quiet));
	}
	if (!done)
		return fail(done.error());
	std::printf("adapted the recogniser to %zu %s (%zu aligned, %.1f min of speech) in "
	            "%.1f s: %s\n",
	            done->takes, args.list.empty() ? "takes" : "recordings", done->takesAligned,
	            done->audioSeconds / 60, done->seconds, args.out.c_str());
	return kExitOk;
}

} // namespace

void addAdaptRecogniserCommand(CLI::App &app, int &exitCode)
{
	auto args = std::make_shared<AdaptRecogniserArgs>();
	CLI::App *cmd = addCommand(
	        app, "adapt-recogniser",
	        "Adapt the speech drive's phone recogniser to the corpus's speaker",
	        "Adapt pocketsphinx's en-us acoustic model to the speaker of a corpus: MAP\n"
	        "re-estimation (sphinxtrain's bw and map_adapt) on every take's audio, with the\n"
	        "take's phone labels (align's) as its transcript. Writes a pocketsphinx model\n"
	        "folder, for `live --drive speech --acoustic-model DIR` and `eval phones\n"
	        "--acoustic-model DIR`. --holdout N leaves out the takes eval synth and eval\n"
	        "live-speech hold out (eval live-speech --adapt-recogniser does that itself).\n"
	        "--list FILE adapts to recordings of a voice alone (WAV and transcript a line),\n"
	        "their phones by forced alignment as align would label them.");
	CLI::Option *corpus =
	        cmd->add_option("--corpus", args->corpus, "Labelled corpus of the speaker");
	cmd->add_option("--list", args->list,
	                "Recordings of the speaker instead (WAV), one PATH<TAB>TRANSCRIPT a "
	                "line as corpus add --list reads them; their phones by forced alignment")
	        ->excludes(corpus);
	addAlignerOptions(*cmd, args->aligner);
	cmd->add_option("--out", args->out, "The adapted model folder")->required();
	cmd->add_option("--labels", args->options.labelsName, "Phone labels of each take")
	        ->capture_default_str();
	cmd->add_option("--base-model", args->options.baseModel,
	                "The acoustic model to adapt (default: Debian's en-us)")
	        ->capture_default_str();
	cmd->add_option("--holdout", args->holdout,
	                "Leave out the takes eval synth holds out with --holdout N")
	        ->check(CLI::NonNegativeNumber);
	cmd->add_option("--holdout-shift", args->holdoutShift, "With --holdout, as eval synth's")
	        ->check(CLI::NonNegativeNumber);
	cmd->add_flag("-q,--quiet", args->quiet, "No progress on stderr");
	cmd->callback([args, &exitCode] {
		if (args->corpus.empty() == args->list.empty()) {
			exitCode = fail("adapt-recogniser: give --corpus DIR or --list FILE",
			                kExitUsage);
			return;
		}
		if (!args->list.empty() && (args->holdout > 0 || args->holdoutShift > 0)) {
			exitCode =
			        fail("adapt-recogniser: --holdout goes with --corpus", kExitUsage);
			return;
		}
		if (args->holdoutShift > 0 && args->holdout == 0) {
			exitCode = fail("adapt-recogniser: --holdout-shift goes with --holdout N",
			                kExitUsage);
			return;
		}
		exitCode = runAdaptRecogniser(*args);
	});
}

} // namespace th::cli
