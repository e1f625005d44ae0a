#pragma once

// Running another program to its end, for the few jobs that Debian packages
// only as programs and not as libraries (sphinxtrain's Baum-Welch and MAP
// tools). Its output goes to a log file, never to our terminal, and a failure
// names the program, how it ended and the log.

#include <span>
#include <string>

#include "platform/error.h"
#include "platform/file.h"

namespace th {

// Runs argv[0] (a path; PATH is not searched) with `argv`, standard input
// from /dev/null and standard output and error appended to `log`, and waits
// for it. NotFound when the program is not there or not executable; Io,
// naming the program, its exit status or signal and the log, when
// it fails.
Status runProgram(std::span<const std::string> argv, const fs::path &log);

} // namespace th
