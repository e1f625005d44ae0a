// talkinghead fixture: write the synthetic talking-face corpus.

#include <cstdio>

#include "app/cli.h"
#include "capture/corpus_layout.h"
#include "fixtures/fixture_generator.h"
#include "platform/output_set.h"
#include "tracking/contact_sheet.h"

namespace th::cli {

namespace {

struct FixtureArgs {
	FixtureOptions options;
	std::string out;
	std::string contactSheet;
	int sheetFrames = 12;
	bool quiet = false;
};

int runFixture(FixtureArgs &args)
{
	// The corpus and its contact sheet are written beside their targets and
	// renamed into place together once both exist: a failure or an
	// interrupt part-way leaves no half corpus behind. The corpus folder must
	// be new or empty, as for `corpus create`.
	std::error_code ec;
	if (fs::is_directory(args.out, ec) && !fs::is_empty(args.out, ec))
		return fail(args.out + ": folder is not empty (" +
		            (fs::exists(fs::path(args.out) / corpus_file::kCorpusJson, ec)
		                     ? "a corpus is already there"
		                     : "refusing to mix a corpus with other files") +
		            ")");
	OutputSet outputs;
	Result<fs::path> corpusDir =
	        outputs.stageFolder(args.out, [](const std::string &) { return false; });
	if (!corpusDir)
		return fail(corpusDir.error());
	fs::path sheetFile;
	if (!args.contactSheet.empty()) {
		if (fs::path(args.contactSheet)
		            .lexically_normal()
		            .string()
		            .starts_with(fs::path(args.out).lexically_normal().string() + "/"))
			return fail(args.contactSheet +
			            ": the contact sheet cannot go inside the corpus folder");
		Result<fs::path> sheet = outputs.stageFile(args.contactSheet);
		if (!sheet)
			return fail(sheet.error());
		sheetFile = *sheet;
	}

	args.options.out = *corpusDir;
	FixtureProgress progress;
	if (!args.quiet)
		progress = [](int done, int all, const std::string &id) {
			std::fprintf(stderr, "\rfixture: %d/%d takes (%s)   ", done, all,
			             id.c_str());
			if (done == all)
				std::fprintf(stderr, "\n");
		};
	if (Status s = generateFixtureCorpus(args.options, progress); !s)
		return fail(outputs.explain(s.error()));

	if (!sheetFile.empty()) {
		Result<std::vector<SheetTile>> tiles =
		        sampleCorpusTiles(*corpusDir, args.sheetFrames);
		if (!tiles)
			return fail(outputs.explain(tiles.error()));
		if (Status w = writePng(sheetFile, composeContactSheet(*tiles, 4)); !w)
			return fail(outputs.explain(w.error()));
	}
	if (Status c = outputs.commit(); !c)
		return fail(c.error());
	std::printf("fixture corpus written to %s (%d takes, seed %llu)\n", args.out.c_str(),
	            args.options.takes, static_cast<unsigned long long>(args.options.seed));
	if (!sheetFile.empty())
		std::printf("contact sheet written to %s\n", args.contactSheet.c_str());
	return kExitOk;
}

} // namespace

void addFixtureCommand(CLI::App &app, int &exitCode)
{
	auto args = std::make_shared<FixtureArgs>();
	CLI::App *cmd = addCommand(
	        app, "fixture", "Write the synthetic talking-face corpus",
	        "Write the synthetic talking-face corpus that stands in for the head-mounted "
	        "camera\n"
	        "and microphone: take k is fixture sentence k spoken by espeak-ng (phones.lab "
	        "holds\n"
	        "espeak-ng's own phone times) and a procedurally drawn face articulating it at\n"
	        "360x288, 25 fps, with the exact 68 iBUG landmarks of every frame in "
	        "landmarks.csv.\n"
	        "The same arguments give byte-identical landmarks, labels and audio.");
	cmd->add_option("--out", args->out, "Corpus folder to create")->required();
	cmd->add_option("--takes", args->options.takes, "Number of takes (sentences)")
	        ->capture_default_str()
	        ->check(CLI::PositiveNumber);
	cmd->add_option("--first", args->options.firstTake, "Sentence number of the first take")
	        ->capture_default_str()
	        ->check(CLI::PositiveNumber);
	cmd->add_option("--seed", args->options.seed,
	                "Seed for head motion, blinks, sensor noise and lighting drift")
	        ->capture_default_str();
	cmd->add_option(
	           "--blink-rate", args->options.blinksPerMinute,
	           "The talker's mean blinks per minute: 4.5 reading (the default), about 17 at "
	           "rest, 26 in conversation; 0: none")
	        ->capture_default_str()
	        ->check(CLI::Range(0.0, 60.0));
	cmd->add_option("--quality", args->options.jpegQuality,
	                "MJPEG quality of the video (1-100)")
	        ->capture_default_str()
	        ->check(CLI::Range(1, 100));
	cmd->add_option("--threads", args->options.threads, "Worker threads (0: every core)")
	        ->capture_default_str()
	        ->check(CLI::NonNegativeNumber);
	cmd->add_option("--contact-sheet", args->contactSheet,
	                "Also write a PNG of frames from the corpus with their landmarks drawn");
	cmd->add_option("--sheet-frames", args->sheetFrames, "Frames on the contact sheet")
	        ->capture_default_str()
	        ->check(CLI::PositiveNumber);
	cmd->add_flag("-q,--quiet", args->quiet, "No progress on stderr");
	cmd->callback([args, &exitCode] { exitCode = runFixture(*args); });
}

} // namespace th::cli
