#include "app/cli.h"

#include <cstdio>

namespace th::cli {

int fail(const Error &error)
{
	std::fprintf(stderr, "talkinghead: %s\n", error.message().c_str());
	return error.code() == ErrorCode::InvalidArgument ? kExitUsage : kExitFailure;
}

int fail(const std::string &message, int code)
{
	std::fprintf(stderr, "talkinghead: %s\n", message.c_str());
	return code;
}

void addSynthesisOptions(CLI::App &cmd, SynthesisOptions &options)
{
	cmd.add_option("-n,--units", options.units, "Examples blended per phone (n)")
	        ->capture_default_str()
	        ->check(CLI::Range(1, 100));
	cmd.add_option("--context", options.context, "Context width C of Eq. (3)")
	        ->capture_default_str()
	        ->check(CLI::Range(0, 16));
	cmd.add_option("--smooth-hz", options.smoothingHz,
	               "Cut-off of the smoothing spline, Hz (0: none)")
	        ->capture_default_str();
}

} // namespace th::cli
