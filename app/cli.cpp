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

} // namespace th::cli
