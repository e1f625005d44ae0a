#include "platform/subprocess.h"

#include <cerrno>
#include <cstring>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

namespace th {

namespace {

class Fd
{
public:
	explicit Fd(int fd) : fd_(fd) {}
	~Fd()
	{
		if (fd_ >= 0)
			::close(fd_);
	}
	Fd(const Fd &) = delete;
	Fd &operator=(const Fd &) = delete;
	int get() const { return fd_; }

private:
	int fd_;
};

class SpawnActions
{
public:
	SpawnActions() { posix_spawn_file_actions_init(&actions_); }
	~SpawnActions() { posix_spawn_file_actions_destroy(&actions_); }
	SpawnActions(const SpawnActions &) = delete;
	SpawnActions &operator=(const SpawnActions &) = delete;
	posix_spawn_file_actions_t *get() { return &actions_; }

private:
	posix_spawn_file_actions_t actions_;
};

} // namespace

Status runProgram(std::span<const std::string> argv, const fs::path &log)
{
	if (argv.empty())
		return Error(ErrorCode::InvalidArgument, "runProgram: no program given");
	const std::string &program = argv.front();
	if (::access(program.c_str(), X_OK) != 0)
		return Error(ErrorCode::NotFound, program + ": " + std::strerror(errno));

	Fd opened(::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644));
	if (opened.get() < 0)
		return Error(ErrorCode::Io, log.string() + ": " + std::strerror(errno));
	// Above the standard descriptors, so that opening /dev/null as the
	// child's stdin cannot land on it when ours are closed.
	Fd logFd(::fcntl(opened.get(), F_DUPFD_CLOEXEC, 3));
	if (logFd.get() < 0)
		return Error(ErrorCode::Io, log.string() + ": " + std::strerror(errno));
	SpawnActions actions;
	if (int rc = posix_spawn_file_actions_addopen(actions.get(), 0, "/dev/null", O_RDONLY, 0);
	    rc != 0)
		return Error(ErrorCode::Io, program + ": cannot prepare: " + std::strerror(rc));
	for (int fd : { 1, 2 })
		if (int rc = posix_spawn_file_actions_adddup2(actions.get(), logFd.get(), fd);
		    rc != 0)
			return Error(ErrorCode::Io,
			             program + ": cannot prepare: " + std::strerror(rc));

	std::vector<char *> args;
	args.reserve(argv.size() + 1);
	for (const std::string &a : argv)
		args.push_back(const_cast<char *>(a.c_str()));
	args.push_back(nullptr);

	pid_t pid = 0;
	if (int rc = posix_spawn(&pid, program.c_str(), actions.get(), nullptr, args.data(),
	                         environ);
	    rc != 0)
		return Error(ErrorCode::Io, program + ": cannot start: " + std::strerror(rc));
	int status = 0;
	while (::waitpid(pid, &status, 0) < 0)
		if (errno != EINTR)
			return Error(ErrorCode::Io,
			             program + ": lost while waiting: " + std::strerror(errno));
	if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
		return {};
	const std::string how = WIFEXITED(status)
	                                ? "exit status " + std::to_string(WEXITSTATUS(status))
	                                : "signal " + std::to_string(WTERMSIG(status));
	return Error(ErrorCode::Io, program + " failed (" + how + "); see " + log.string());
}

} // namespace th
