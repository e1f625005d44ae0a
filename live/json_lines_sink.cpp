#include "live/json_lines_sink.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "live/json_text.h"

namespace th {

namespace {

// A frame with 68 landmarks and a few dozen parameters is about 4 KB.
constexpr size_t kReserve = 16384;
// How long a line waits for a reader that is not taking bytes before it is
// dropped, and how long a started line waits before the sink gives up.
constexpr int kLineWaitMs = 200;
constexpr int kStallMs = 2000;

} // namespace

Result<std::unique_ptr<JsonLinesSink>> JsonLinesSink::open(const std::string &target)
{
	if (target == "-")
		return onDescriptor(STDOUT_FILENO, target);
	sockaddr_un address{};
	address.sun_family = AF_UNIX;
	if (target.empty() || target.size() >= sizeof(address.sun_path))
		return Error(ErrorCode::InvalidArgument,
		             "JSON sink '" + target +
		                     "': expected - or a socket path shorter than " +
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
	return std::unique_ptr<JsonLinesSink>(new JsonLinesSink(fd, true, true, target));
}

std::unique_ptr<JsonLinesSink> JsonLinesSink::onDescriptor(int fd, std::string name)
{
	return std::unique_ptr<JsonLinesSink>(new JsonLinesSink(fd, false, false, std::move(name)));
}

JsonLinesSink::JsonLinesSink(int fd, bool ownsFd, bool socket, std::string target)
        : fd_(fd), ownsFd_(ownsFd), socket_(socket), target_(std::move(target))
{
	line_.reserve(kReserve);
}

JsonLinesSink::~JsonLinesSink()
{
	if (ownsFd_)
		::close(fd_);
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
		const ssize_t n = socket_ ? ::send(fd_, line.data() + done, chunk,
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
		std::string reason = std::strerror(err);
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
