#pragma once

// Runs a piece of a test in a forked child under resource limits, so that a
// test can make writes fail part-way (RLIMIT_FSIZE: a full disk, as far as the
// writer can tell) or cap the memory a reader may take (RLIMIT_AS), without
// limiting the test process itself.
//
// Call it before the test starts threads of its own: a forked child has only
// the calling thread.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "platform/error.h"

namespace th::test {

struct ChildLimits {
	// RLIMIT_FSIZE in bytes: a write past it fails with EFBIG (SIGXFSZ is
	// ignored in the child), as a write to a full disk fails with ENOSPC.
	std::optional<uint64_t> fileSize;
	// Address space the child may add to what it has when it starts. Not set
	// under AddressSanitizer or ThreadSanitizer, which reserve terabytes of
	// address space for their shadow memory; there, an allocation over 1 GiB
	// is itself a failure (limited_child.cpp sets max_allocation_size_mb).
	std::optional<uint64_t> extraAddressSpace;
};

struct ChildOutcome {
	enum class End { Ok, Failed, Threw, OutOfMemory, Crashed };
	End end = End::Crashed;
	// The Status's message (Failed), the exception's what() (Threw), or how
	// the child ended (Crashed).
	std::string message;

	bool ok() const { return end == End::Ok; }
	bool failedCleanly() const { return end == End::Failed; }
	std::string describe() const;
};

// Limits with only RLIMIT_FSIZE set, to `bytes`.
ChildLimits fileSizeLimit(uint64_t bytes);

// Forks; the child sets the limits, runs `body`, reports its Status (or the
// exception that escaped it) through a pipe and ends with _exit.
ChildOutcome runLimited(const ChildLimits &limits, const std::function<Status()> &body);

// The sanitizers this binary was built with reserve the address space
// RLIMIT_AS would limit.
bool addressSpaceLimitAvailable();

} // namespace th::test
