// talkinghead corpus: add recordings to a corpus, check it and summarise it.

#include <cstdio>

#include "app/cli.h"
#include "capture/corpus.h"
#include "capture/corpus_check.h"
#include "capture/corpus_layout.h"
#include "capture/corpus_summary.h"
#include "capture/take_import.h"
#include "capture/take_list.h"
#include "capture/take_repair.h"
#include "platform/htk_label.h"
#include "synth/speech/phone_set.h"
#include "tracking/corpus_tracking.h"

namespace th::cli {

RepairOutcome repairCorpusTakes(Corpus &corpus)
{
	RepairOutcome outcome;
	for (const std::string &id : partialTakes(corpus)) {
		outcome.found++;
		Result<TakeRepair> r = repairPartialTake(corpus, id);
		if (!r) {
			outcome.failed++;
			std::fprintf(stderr, "talkinghead: %s\n", r.error().message().c_str());
			continue;
		}
		outcome.repaired++;
		if (r->removed) {
			std::fprintf(stderr,
			             "removed take %s: it was cut off before anything of it was "
			             "written for good\n",
			             id.c_str());
			continue;
		}
		std::fprintf(stderr,
		             "repaired take %s: %lld frames (%.2f s) kept of %lld recorded, "
		             "%lld of %lld audio samples\n",
		             id.c_str(), static_cast<long long>(r->framesKept), r->seconds,
		             static_cast<long long>(r->framesFound),
		             static_cast<long long>(r->audioFramesKept),
		             static_cast<long long>(r->audioFramesFound));
	}
	for (const std::string &id : unlistedTakes(corpus)) {
		outcome.found++;
		if (Status s = corpus.registerTake(id); !s) {
			outcome.failed++;
			std::fprintf(stderr, "talkinghead: %s\n", s.error().message().c_str());
			continue;
		}
		outcome.repaired++;
		std::fprintf(stderr,
		             "listed take %s: it was committed, and the recorder stopped before "
		             "listing it in corpus.json\n",
		             id.c_str());
	}
	return outcome;
}

namespace {

int runCheck(const std::string &dir)
{
	// The phone set is synth's and the tracking files tracking's: capture's
	// check learns their rules from here.
	CorpusCheckOptions options;
	options.knownPhone = [](std::string_view name) {
		return static_cast<bool>(phoneFromName(name));
	};
	options.takeChecks.push_back(checkTakeTrajectory);
	std::vector<CheckFault> faults = checkCorpus(dir, options);
	for (const CheckFault &f : faults)
		std::fprintf(stderr, "%s: %s\n", f.file.string().c_str(), f.fault.c_str());
	if (!faults.empty()) {
		std::fprintf(stderr, "talkinghead: %s: %zu fault%s\n", dir.c_str(), faults.size(),
		             faults.size() == 1 ? "" : "s");
		return kExitFailure;
	}
	Result<Corpus> corpus = Corpus::open(dir);
	if (!corpus)
		return fail(corpus.error());
	std::printf("%s: ok (%zu takes)\n", dir.c_str(), corpus->info().takes.size());
	return kExitOk;
}

// Also what `record` runs on start (repairCorpusTakes in cli.h).
int runRepair(const std::string &dir)
{
	Result<Corpus> corpus = Corpus::open(dir);
	if (!corpus)
		return fail(corpus.error());
	const RepairOutcome outcome = repairCorpusTakes(*corpus);
	if (outcome.found == 0)
		std::printf("%s: no interrupted takes\n", dir.c_str());
	return outcome.failed == 0 ? kExitOk : kExitFailure;
}

int runInfo(const std::string &dir)
{
	Result<Corpus> corpus = Corpus::open(dir);
	if (!corpus)
		return fail(corpus.error());
	const CorpusInfo &ci = corpus->info();
	Result<CorpusSummary> sum = summariseCorpus(*corpus);
	if (!sum)
		return fail(sum.error());
	std::printf("corpus      %s\n", dir.c_str());
	std::printf("speaker     %s\n", ci.speaker.c_str());
	std::printf("video       %dx%d at %g fps\n", ci.width, ci.height, ci.fps);
	std::printf("audio       %d Hz, %d channel%s\n", ci.audioRate, ci.audioChannels,
	            ci.audioChannels == 1 ? "" : "s");
	std::printf("takes       %zu (%zu incomplete)\n", sum->takes, sum->incompleteTakes);
	std::printf("frames      %lld (%.1f s)\n", static_cast<long long>(sum->frames),
	            sum->seconds);
	std::printf("phones      %zu spoken, %zu distinct, %zu distinct diphones\n",
	            sum->spokenPhones, sum->phones.size(), sum->diphones);
	std::printf("labelled    %zu of %zu takes (%s)\n", sum->labelledTakes, sum->takes,
	            corpus_file::kPhones);
	std::printf("phone counts");
	for (const auto &[p, n] : sum->phones)
		std::printf(" %s:%zu", p.c_str(), n);
	std::printf("\n");
	return kExitOk;
}

struct AddArgs {
	std::string dir;
	std::string video;
	std::string transcript;
	std::string id;
	std::string list;
	int quality = TakeImportOptions{}.jpegQuality;
	bool quiet = false;
};

void printAdded(const std::string &dir, const fs::path &recording, const TakeImportReport &r)
{
	std::printf("%s: take %s%s from %s: %lld frames (%s %s), %lld audio frames, the "
	            "audio starting %+.1f ms from the first frame\n",
	            dir.c_str(), r.id.c_str(), r.createdCorpus ? " (a new corpus)" : "",
	            recording.string().c_str(), static_cast<long long>(r.frames),
	            r.sourceCodec.c_str(), r.copiedMjpeg ? "stored as it was" : "as MJPEG",
	            static_cast<long long>(r.audioFrames),
	            static_cast<double>(r.audioOffsetNs) * 1e-6);
}

int runAddList(const AddArgs &args)
{
	Result<std::vector<TakeListEntry>> entries = readTakeList(args.list);
	if (!entries)
		return fail(entries.error());
	size_t added = 0;
	for (const TakeListEntry &e : *entries) {
		TakeImportOptions options;
		options.recording = e.recording;
		options.transcript = e.transcript;
		options.jpegQuality = args.quality;
		Result<TakeImportReport> r = importTake(args.dir, options);
		if (!r) {
			// Each take stands alone: one bad recording does not cost the others.
			std::fprintf(stderr, "talkinghead: %s:%d: %s\n", args.list.c_str(), e.line,
			             r.error().message().c_str());
			continue;
		}
		added++;
		if (!args.quiet)
			printAdded(args.dir, e.recording, *r);
	}
	std::printf("%s: %zu of %zu recordings added\n", args.dir.c_str(), added, entries->size());
	return added == entries->size() ? kExitOk : kExitFailure;
}

int runAdd(const AddArgs &args)
{
	if (int rc = refuseOutputsThatAreInputs({ args.dir }, { args.video, args.list }))
		return rc;
	if (!args.list.empty())
		return runAddList(args);
	if (args.video.empty() || args.transcript.empty())
		return fail(
		        "corpus add: give --video FILE and --transcript TEXT|FILE, or --list FILE",
		        kExitUsage);
	TakeImportOptions options;
	options.recording = args.video;
	options.id = args.id;
	options.jpegQuality = args.quality;
	options.transcript = args.transcript;
	std::error_code ec;
	if (fs::is_regular_file(args.transcript, ec)) {
		Result<std::string> text = readTranscriptFile(args.transcript);
		if (!text)
			return fail(text.error());
		options.transcript = *text;
	}
	Result<TakeImportReport> r = importTake(args.dir, options);
	if (!r)
		return fail(r.error());
	printAdded(args.dir, options.recording, *r);
	return kExitOk;
}

} // namespace

void addCorpusCommand(CLI::App &app, int &exitCode)
{
	CLI::App *cmd =
	        app.add_subcommand("corpus", "Add recordings to a corpus, check it, summarise it");
	cmd->require_subcommand(1);

	auto add = std::make_shared<AddArgs>();
	CLI::App *addCmd = addCommand(
	        *cmd, "add",
	        "Make a recording (an MP4 with sound, ...) a take: --video FILE --transcript "
	        "TEXT|FILE, or --list FILE",
	        "Make any recording FFmpeg reads with a video and an audio stream a take of the\n"
	        "corpus DIR (made, with the recording's frame size, frame rate and audio rate,\n"
	        "when DIR is missing or empty). MJPEG is stored as it is, other video encoded as\n"
	        "MJPEG; frame times are the container's; the audio is resampled to the corpus\n"
	        "rate and laid on the frames' clock by the streams' start times. The transcript\n"
	        "is TEXT, or the text of the file it names. --list FILE takes one\n"
	        "PATH<TAB>TRANSCRIPT a line (paths relative to the list): every line is checked\n"
	        "first, then each recording becomes a take of its own, a failed one named by its\n"
	        "line while the others go on; exit 1 if any failed. A failed add leaves nothing.");
	addCmd->add_option("DIR", add->dir, "Corpus folder (made when missing or empty)")
	        ->required();
	CLI::Option *video = addCmd->add_option("--video", add->video, "The recording");
	CLI::Option *transcript = addCmd->add_option(
	        "--transcript", add->transcript, "What is said: the text, or a file holding it");
	CLI::Option *id = addCmd->add_option(
	        "--id", add->id, "Take id (default: the next in the corpus's numbering)");
	addCmd->add_option("--list", add->list,
	                   "A file of PATH<TAB>TRANSCRIPT lines, one take each")
	        ->excludes(video)
	        ->excludes(transcript)
	        ->excludes(id);
	addCmd->add_option("--quality", add->quality,
	                   "JPEG quality when the video is re-encoded (1-100)")
	        ->capture_default_str()
	        ->check(CLI::Range(1, 100));
	addCmd->add_flag("-q,--quiet", add->quiet, "With --list, only the summary and faults");
	addCmd->callback([add, &exitCode] { exitCode = runAdd(*add); });

	auto checkDir = std::make_shared<std::string>();
	CLI::App *check = addCommand(
	        *cmd, "check", "Verify every take of a corpus; name each bad file and its fault",
	        "Verify every take of a corpus: files present and parseable, frame counts of\n"
	        "video, frames.csv and landmarks.csv agreeing, audio length matching the\n"
	        "frames within one frame, labels inside the audio. Prints each bad file and\n"
	        "its fault and exits 1 when there is any.");
	check->add_option("DIR", *checkDir, "Corpus folder")->required();
	check->callback([checkDir, &exitCode] { exitCode = runCheck(*checkDir); });

	auto repairDir = std::make_shared<std::string>();
	CLI::App *repair = addCommand(
	        *cmd, "repair", "Finish the takes an interrupted recording left behind",
	        "Finish every take an interrupted recording left in DIR/takes/.ID.partial\n"
	        "(the recorder killed, the machine reset, the disk full): the frames that\n"
	        "are whole in both video.avi and frames.csv are kept, with the audio up to\n"
	        "the same time, and the take is registered. `record` does this on start.\n"
	        "A take that cannot be repaired is named with its fault and left as it\n"
	        "was; the command then exits 1.");
	repair->add_option("DIR", *repairDir, "Corpus folder")->required();
	repair->callback([repairDir, &exitCode] { exitCode = runRepair(*repairDir); });

	auto infoDir = std::make_shared<std::string>();
	CLI::App *info = cmd->add_subcommand(
	        "info",
	        "Summarise a corpus: takes, frames, duration, audio format, phone coverage");
	info->add_option("DIR", *infoDir, "Corpus folder")->required();
	info->callback([infoDir, &exitCode] { exitCode = runInfo(*infoDir); });
}

} // namespace th::cli
