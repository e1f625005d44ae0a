#include "live/json_lines_sink.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "live/json_text.h"
#include "platform/file.h"

namespace th {

namespace {

// A frame with 68 landmarks and a few dozen parameters is about 4 KB.
constexpr size_t kReserve = 16384;
// How long a line waits for a reader that is not taking bytes before it is
// dropped, and how long a started line waits before the sink gives up.
constexpr int kLineWaitMs = 200;
constexpr int kStallMs = 2000;

bool namedAsJsonFile(const std::string &target)
{
	const std::string ext = fs::path(target).extension().string();
	return ext == ".jsonl" || ext == ".ndjson" || ext == ".json";
}

} // namespace

Result<std::unique_ptr<JsonLinesSink>> JsonLinesSink::open(const std::string &target)
{
	if (target == "-")
		return onDescriptor(STDOUT_FILENO, target);
	if (target.empty())
		return Error(ErrorCode::InvalidArgument,
		             "JSON sink: expected -, a socket, a named pipe or a file");
	// What the path is decides what the sink does, as for --text's input; stat
	// follows a link to a socket or a pipe, checkOutputFile refuses one to a
	// file (the journal would write through it).
	struct stat st {
	};
	const int statErr = ::stat(target.c_str(), &st) == 0 ? 0 : errno;
	if (statErr == 0) {
		if (S_ISSOCK(st.st_mode))
			return connectSocket(target);
		if (S_ISFIFO(st.st_mode)) {
			// Without a reader, a blocking open would wait for one forever.
			const int fd = ::open(target.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
			if (fd < 0) {
				const int err = errno;
				return Error(err == ENXIO ? ErrorCode::NotFound : ErrorCode::Io,
				             "JSON sink '" + target + "': " +
				                     (err == ENXIO
				                              ? std::string("no reader has the "
				                                            "named pipe open")
				                              : std::strerror(err)));
			}
			return std::unique_ptr<JsonLinesSink>(
			        new JsonLinesSink(fd, Kind::Pipe, target));
		}
	} else if (statErr != ENOENT || !namedAsJsonFile(target)) {
		if (statErr == ENOENT)
			return Error(ErrorCode::NotFound,
			             "JSON sink '" + target +
			                     "': nothing listening there (no such socket); a file "
			                     "to write is named .jsonl, .ndjson or .json");
		return Error(ErrorCode::Io,
		             "JSON sink '" + target + "': " + std::strerror(statErr));
	}
	if (Status s = checkOutputFile(target); !s)
		return Error(s.error().code(), "JSON sink: " + s.error().message());
	// O_NOFOLLOW and O_NONBLOCK: a link or a pipe put there since the checks
	// above is refused or fails rather than written through or waited on.
	const int fd =
	        ::open(target.c_str(),
	               O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0644);
	if (fd < 0)
		return Error(ErrorCode::Io, "JSON sink '" + target + "': " + std::strerror(errno));
	return std::unique_ptr<JsonLinesSink>(new JsonLinesSink(fd, Kind::File, target));
}

Result<std::unique_ptr<JsonLinesSink>> JsonLinesSink::connectSocket(const std::string &target)
{
	sockaddr_un address{};
	address.sun_family = AF_UNIX;
	if (target.size() >= sizeof(address.sun_path))
		return Error(ErrorCode::InvalidArgument,
		             "JSON sink '" + target + "': a socket path must be shorter than " +
		                     std::to_string(sizeof(address.sun_path)) + " bytes");
	std::memcpy(address.sun_path, target.c_str(), target.size() + 1);
	const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
	if (fd < 0)
		return Error(ErrorCode::Io, "JSON sink '" + target + "': " + std::strerror(errno));
	if (::connect(fd, reinterpret_cast<const sockaddr *>(&address), sizeof(address)) != 0) {
		const int err = errno;
		::close(fd);
		return Error(err == ENOENT || err == ECONNREFUSED ? ErrorCode::NotFound
		                                                  : ErrorCode::Io,
		             "JSON sink '" + target + "': nothing listening there (" +
		                     std::strerror(err) + ")");
	}
	return std::unique_ptr<JsonLinesSink>(new JsonLinesSink(fd, Kind::Socket, target));
}

std::unique_ptr<JsonLinesSink> JsonLinesSink::onDescriptor(int fd, std::string name)
{
	return std::unique_ptr<JsonLinesSink>(
	        new JsonLinesSink(fd, Kind::Descriptor, std::move(name)));
}

JsonLinesSink::JsonLinesSink(int fd, Kind kind, std::string target)
        : fd_(fd), kind_(kind), target_(std::move(target))
{
	line_.reserve(kReserve);
}

JsonLinesSink::~JsonLinesSink()
{
	if (kind_ != Kind::Descriptor && fd_ >= 0)
		::close(fd_);
}

Status JsonLinesSink::finish()
{
	if (kind_ != Kind::File || fd_ < 0)
		return Status::success();
	const bool synced = ::fsync(fd_) == 0;
	const int syncErr = errno;
	const bool closed = ::close(fd_) == 0;
	const int closeErr = errno;
	fd_ = -1;
	if (!synced || !closed)
		return Error(ErrorCode::Io, "JSON sink '" + target_ + "': " +
		                                    std::strerror(synced ? closeErr : syncErr));
	return Status::success();
}

const std::string &JsonLinesSink::format(const JsonFrame &f)
{
	using namespace json_text;
	std::string &o = line_;
	o.clear();
	o += '{';
	intField(o, "seq", f.sequence, true);
	intField(o, "t_capture_ns", f.captureNs);
	intField(o, "t_sink_ns", f.sinkNs);
	o += ',';
	key(o, "pose");
	o += '{';
	field(o, "scale", f.scale, true);
	field(o, "angle", f.angle);
	field(o, "tx", f.tx);
	field(o, "ty", f.ty);
	o += "},";
	key(o, "b_s");
	array(o, f.bs);
	o += ',';
	key(o, "b_a");
	array(o, f.ba);
	o += ',';
	key(o, "landmarks");
	array(o, f.landmarks);
	o += ',';
	key(o, "blendshapes");
	o += '{';
	for (int i = 0; i < kNumBlendshapes; ++i) {
		const auto s = static_cast<Blendshape>(i);
		field(o, blendshapeName(s), static_cast<double>(f.blendshapes[s]), i == 0);
	}
	o += '}';
	field(o, "confidence", f.confidence);
	o += ',';
	key(o, "found");
	o += f.found ? "true" : "false";
	field(o, "live_weight", f.liveWeight);
	o += "}\n";
	return o;
}

// Waits until the descriptor takes more bytes, up to `ms`: 1 when it does, 0
// on time-out, -1 (errno set) when the reader has gone or poll fails.
int JsonLinesSink::waitWritable(int ms) const
{
	pollfd p{ fd_, POLLOUT, 0 };
	for (;;) {
		const int n = ::poll(&p, 1, ms);
		if (n < 0 && errno == EINTR)
			continue;
		if (n <= 0)
			return n;
		if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) {
			errno = EPIPE;
			return -1;
		}
		return 1;
	}
}

Status JsonLinesSink::write(const JsonFrame &frame)
{
	if (broken_)
		return Error(ErrorCode::Io, "JSON sink '" + target_ + "': " + brokenReason_);
	if (fd_ < 0)
		return Error(ErrorCode::Io, "JSON sink '" + target_ + "': written after finish()");
	// A reader that is slow for a moment loses whole lines, counted, and the
	// stream stays line-aligned; one that stops in the middle of a line ends
	// the sink, since the rest of the stream could not be parsed. Neither can
	// hold the sink's thread (and so the pipeline's shutdown) for long.
	const std::string &line = format(frame);
	size_t done = 0;
	int err = 0;
	while (done < line.size()) {
		const int ready = waitWritable(done == 0 ? kLineWaitMs : kStallMs);
		if (ready < 0) {
			err = errno;
			break;
		}
		if (ready == 0) {
			if (done == 0) {
				++dropped_;
				return Status::success();
			}
			err = ETIMEDOUT;
			break;
		}
		// On a pipe, POLLOUT promises room for PIPE_BUF bytes, so a chunk of
		// at most that never blocks; a socket is written without waiting.
		const size_t chunk = std::min(line.size() - done, static_cast<size_t>(PIPE_BUF));
		const ssize_t n = kind_ == Kind::Socket ? ::send(fd_, line.data() + done, chunk,
		                                                 MSG_NOSIGNAL | MSG_DONTWAIT)
		                                        : ::write(fd_, line.data() + done, chunk);
		if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK))
			continue;
		if (n <= 0) {
			err = n < 0 ? errno : EPIPE;
			break;
		}
		done += static_cast<size_t>(n);
	}
	if (done < line.size()) {
		++failed_;
		std::string reason =
		        err == EPIPE || err == ECONNRESET
		                ? "the reader went away (" + std::string(std::strerror(err)) + ")"
		                : std::string(std::strerror(err));
		if (done > 0) {
			broken_ = true;
			brokenReason_ =
			        err == ETIMEDOUT
			                ? "the reader stopped reading in the middle of a line"
			                : "a line was cut short (" + reason + ")";
			reason = brokenReason_;
		}
		return Error(ErrorCode::Io, "JSON sink '" + target_ + "': " + reason);
	}
	++written_;
	return Status::success();
}

} // namespace th
