// talkinghead: record a talker, build a person-specific face model, track and
// encode the corpus, synthesise visual speech and animate an avatar (Theobald et
// al., "2.5D Visual Speech Synthesis Using Appearance Models").

#include <csignal>
#include <cstdio>
#include <exception>
#include <new>

#include "app/cli.h"
#include "platform/log.h"

int main(int argc, char **argv)
{
	// A reader that goes away (`talkinghead ... | head`) is a write error that
	// the command reports, not a signal that kills it mid-write.
	std::signal(SIGPIPE, SIG_IGN);
	CLI::App app{ "talkinghead: 2.5D visual speech synthesis with appearance models.\n"
		      "Every command documents itself: talkinghead <command> --help." };
	app.require_subcommand(1);
	app.set_version_flag("--version", "talkinghead 0.1.0");
	int verbosity = 0;
	app.add_flag("-v,--verbose", verbosity, "Log progress (-v) or everything (-vv) to stderr");
	app.parse_complete_callback([&] {
		if (verbosity >= 2)
			th::setLogLevel("*", th::LogLevel::Debug);
		else if (verbosity == 1)
			th::setLogLevel("*", th::LogLevel::Info);
	});

	int exitCode = th::cli::kExitOk;
	th::cli::addFixtureCommand(app, exitCode);
	th::cli::addCorpusCommand(app, exitCode);
	th::cli::addRecordCommand(app, exitCode);
	th::cli::addLabelCommand(app, exitCode);
	th::cli::addTrainCommand(app, exitCode);
	th::cli::addTrackCommand(app, exitCode);
	th::cli::addEvalCommand(app, exitCode);
	th::cli::addCodebookCommand(app, exitCode);
	th::cli::addAlignCommand(app, exitCode);
	th::cli::addAdaptRecogniserCommand(app, exitCode);
	th::cli::addSynthCommand(app, exitCode);
	th::cli::addAvatarCommand(app, exitCode);
	th::cli::addRenderCommand(app, exitCode);
	th::cli::addLiveCommand(app, exitCode);
	th::cli::addDevicesCommand(app, exitCode);

	try {
		app.parse(argc, argv);
	} catch (const CLI::CallForHelp &e) {
		return app.exit(e);
	} catch (const CLI::CallForAllHelp &e) {
		return app.exit(e);
	} catch (const CLI::CallForVersion &e) {
		return app.exit(e);
	} catch (const CLI::ParseError &e) {
		app.exit(e);
		return th::cli::kExitUsage;
	} catch (const std::bad_alloc &) {
		// The commands bound every size they read before allocating; this is
		// the last line, for what slipped through, so that a user sees a
		// message and an exit code instead of an abort.
		std::fprintf(stderr,
		             "talkinghead: out of memory: the input asks for more than this "
		             "machine can hold\n");
		return th::cli::kExitFailure;
	} catch (const std::exception &e) {
		std::fprintf(stderr, "talkinghead: internal error (please report it): %s\n",
		             e.what());
		return th::cli::kExitFailure;
	}
	return exitCode;
}
