// talkinghead fixture: write the synthetic talking-face corpus.

#include <cstdio>

#include "app/cli.h"
#include "fixtures/fixture_generator.h"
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
	args.options.out = args.out;
	FixtureProgress progress;
	if (!args.quiet)
		progress = [](int done, int all, const std::string &id) {
			std::fprintf(stderr, "\rfixture: %d/%d takes (%s)   ", done, all,
			             id.c_str());
			if (done == all)
				std::fprintf(stderr, "\n");
		};
	Status s = generateFixtureCorpus(args.options, progress);
	if (!s)
		return fail(s.error());
	std::printf("fixture corpus written to %s (%d takes, seed %llu)\n", args.out.c_str(),
	            args.options.takes, static_cast<unsigned long long>(args.options.seed));

	if (!args.contactSheet.empty()) {
		Result<std::vector<SheetTile>> tiles =
		        sampleCorpusTiles(args.out, args.sheetFrames);
		if (!tiles)
			return fail(tiles.error());
		Status w = writePng(args.contactSheet, composeContactSheet(*tiles, 4));
		if (!w)
			return fail(w.error());
		std::printf("contact sheet written to %s\n", args.contactSheet.c_str());
	}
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
