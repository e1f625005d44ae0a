#include "live/json_lines_sink.h"

#include <cerrno>
#include <cstring>

#include <sys/socket.h>
#include <sys/time.h>
#include <sys/un.h>
#include <unistd.h>

#include "live/json_text.h"

namespace th {

namespace {

// A frame with 68 landmarks and a few dozen parameters is about 4 KB.
constexpr size_t kReserve = 16384;

} // namespace

Result<std::unique_ptr<JsonLinesSink>> JsonLinesSink::open(const std::string &target)
{
	if (target == "-")
		return std::unique_ptr<JsonLinesSink>(
		        new JsonLinesSink(STDOUT_FILENO, false, target));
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
	// A reader that stops reading must not stop the sink's thread for good:
	// a send that cannot finish within this time fails, and is reported.
	const timeval sendTimeout{ 0, 200 * 1000 };
	::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &sendTimeout, sizeof(sendTimeout));
	return std::unique_ptr<JsonLinesSink>(new JsonLinesSink(fd, true, target));
}

JsonLinesSink::JsonLinesSink(int fd, bool ownsFd, std::string target)
        : fd_(fd), ownsFd_(ownsFd), socket_(ownsFd), target_(std::move(target))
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

Status JsonLinesSink::write(const JsonFrame &frame)
{
	const std::string &line = format(frame);
	size_t done = 0;
	while (done < line.size()) {
		const ssize_t n =
		        socket_ ? ::send(fd_, line.data() + done, line.size() - done, MSG_NOSIGNAL)
		                : ::write(fd_, line.data() + done, line.size() - done);
		if (n < 0 && errno == EINTR)
			continue;
		if (n <= 0) {
			++failed_;
			return Error(ErrorCode::Io, "JSON sink '" + target_ + "': " +
			                                    std::strerror(n < 0 ? errno : EPIPE));
		}
		done += static_cast<size_t>(n);
	}
	++written_;
	return Status::success();
}

} // namespace th
