#include "limited_child.h"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <exception>
#include <fstream>
#include <new>
#include <sstream>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define TH_SHADOW_MEMORY 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define TH_SHADOW_MEMORY 1
#endif
#endif

#if defined(TH_SHADOW_MEMORY)
// Under a sanitizer RLIMIT_AS cannot be used, so a single allocation of more
// than 1 GiB is made a fault of its own: no test reader needs one, and a reader
// that believes a header claiming gigabytes asks for exactly that.
extern "C" const char *__asan_default_options() // NOLINT(readability-identifier-naming)
{
	return "max_allocation_size_mb=1024";
}
#endif

namespace th::test {

namespace {

enum : int { kOk = 0, kFailed = 1, kThrew = 2, kOutOfMemory = 3 };

// The child's address space now: the sum of its mappings' sizes.
uint64_t currentAddressSpace()
{
	std::ifstream maps("/proc/self/maps");
	std::string line;
	uint64_t total = 0;
	while (std::getline(maps, line)) {
		unsigned long long from = 0, to = 0;
		if (std::sscanf(line.c_str(), "%llx-%llx", &from, &to) == 2 && to > from)
			total += to - from;
	}
	return total;
}

void writeAll(int fd, const std::string &text)
{
	size_t done = 0;
	while (done < text.size()) {
		ssize_t n = ::write(fd, text.data() + done, text.size() - done);
		if (n < 0 && errno == EINTR)
			continue;
		if (n <= 0)
			return;
		done += static_cast<size_t>(n);
	}
}

[[noreturn]] void child(int fd, const ChildLimits &limits, const std::function<Status()> &body)
{
	std::signal(SIGXFSZ, SIG_IGN);
	if (limits.fileSize) {
		rlimit r{ *limits.fileSize, *limits.fileSize };
		if (::setrlimit(RLIMIT_FSIZE, &r) != 0) {
			writeAll(fd,
			         std::string("setrlimit(RLIMIT_FSIZE): ") + std::strerror(errno));
			::_exit(kThrew);
		}
	}
	if (limits.extraAddressSpace && addressSpaceLimitAvailable()) {
		const uint64_t cap = currentAddressSpace() + *limits.extraAddressSpace;
		rlimit r{ cap, cap };
		if (::setrlimit(RLIMIT_AS, &r) != 0) {
			writeAll(fd, std::string("setrlimit(RLIMIT_AS): ") + std::strerror(errno));
			::_exit(kThrew);
		}
	}
	int code = kOk;
	std::string message;
	try {
		Status s = body();
		if (!s) {
			code = kFailed;
			message = s.error().message();
		}
	} catch (const std::bad_alloc &e) {
		code = kOutOfMemory;
		message = e.what();
	} catch (const std::exception &e) {
		code = kThrew;
		message = e.what();
	} catch (...) {
		code = kThrew;
		message = "an exception that is not a std::exception";
	}
	writeAll(fd, message);
	::close(fd);
	// _exit: the child must not run the test process's exit handlers (or
	// flush its stdio buffers a second time).
	::_exit(code);
}

} // namespace

ChildLimits fileSizeLimit(uint64_t bytes)
{
	ChildLimits limits;
	limits.fileSize = bytes;
	return limits;
}

bool addressSpaceLimitAvailable()
{
#if defined(TH_SHADOW_MEMORY)
	return false;
#else
	return true;
#endif
}

std::string ChildOutcome::describe() const
{
	switch (end) {
	case End::Ok:
		return "succeeded";
	case End::Failed:
		return "failed: " + message;
	case End::Threw:
		return "threw: " + message;
	case End::OutOfMemory:
		return "ran out of memory (std::bad_alloc): " + message;
	case End::Crashed:
		return "crashed: " + message;
	}
	return message;
}

ChildOutcome runLimited(const ChildLimits &limits, const std::function<Status()> &body)
{
	ChildOutcome outcome;
	int fds[2];
	if (::pipe(fds) != 0) {
		outcome.message = std::string("pipe: ") + std::strerror(errno);
		return outcome;
	}
	const pid_t pid = ::fork();
	if (pid < 0) {
		outcome.message = std::string("fork: ") + std::strerror(errno);
		::close(fds[0]);
		::close(fds[1]);
		return outcome;
	}
	if (pid == 0) {
		::close(fds[0]);
		child(fds[1], limits, body);
	}
	::close(fds[1]);
	std::string message;
	char buffer[4096];
	for (;;) {
		ssize_t n = ::read(fds[0], buffer, sizeof buffer);
		if (n < 0 && errno == EINTR)
			continue;
		if (n <= 0)
			break;
		message.append(buffer, static_cast<size_t>(n));
	}
	::close(fds[0]);
	int status = 0;
	while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
	}
	outcome.message = message;
	if (WIFEXITED(status)) {
		switch (WEXITSTATUS(status)) {
		case kOk:
			outcome.end = ChildOutcome::End::Ok;
			break;
		case kFailed:
			outcome.end = ChildOutcome::End::Failed;
			break;
		case kThrew:
			outcome.end = ChildOutcome::End::Threw;
			break;
		case kOutOfMemory:
			outcome.end = ChildOutcome::End::OutOfMemory;
			break;
		default:
			outcome.message = "exit status " + std::to_string(WEXITSTATUS(status)) +
			                  ": " + message;
		}
	} else if (WIFSIGNALED(status)) {
		outcome.message = std::string("signal ") + strsignal(WTERMSIG(status));
	}
	return outcome;
}

} // namespace th::test
