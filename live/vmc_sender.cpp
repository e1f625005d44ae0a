#include "live/vmc_sender.h"

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <string_view>

#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(VmcSender)

namespace {

// Room for a frame's bundle: about 1 KB with 15 blendshapes.
constexpr size_t kBufferSize = 8192;

// OSC 1.0 encoding into a fixed buffer: big-endian 32-bit values, strings
// NUL-terminated and padded to a multiple of 4 bytes. A write that would not fit
// marks the writer failed and writes nothing more.
class OscWriter
{
public:
	OscWriter(char *data, size_t capacity) : data_(data), capacity_(capacity) {}

	size_t size() const { return size_; }
	bool ok() const { return ok_; }

	void int32(uint32_t v)
	{
		if (!room(4))
			return;
		data_[size_++] = static_cast<char>(v >> 24);
		data_[size_++] = static_cast<char>(v >> 16);
		data_[size_++] = static_cast<char>(v >> 8);
		data_[size_++] = static_cast<char>(v);
	}
	void float32(float v) { int32(std::bit_cast<uint32_t>(v)); }
	void string(std::string_view s)
	{
		const size_t padded = (s.size() + 4) & ~size_t{ 3 };
		if (!room(padded))
			return;
		std::memcpy(data_ + size_, s.data(), s.size());
		std::memset(data_ + size_ + s.size(), 0, padded - s.size());
		size_ += padded;
	}
	void raw(std::string_view bytes)
	{
		if (!room(bytes.size()))
			return;
		std::memcpy(data_ + size_, bytes.data(), bytes.size());
		size_ += bytes.size();
	}

	// A bundle element: its size is written before it once it is complete.
	size_t beginElement()
	{
		const size_t at = size_;
		int32(0);
		return at;
	}
	void endElement(size_t at)
	{
		if (!ok_)
			return;
		const auto length = static_cast<uint32_t>(size_ - at - 4);
		const size_t end = size_;
		size_ = at;
		int32(length);
		size_ = end;
	}

private:
	bool room(size_t n)
	{
		ok_ = ok_ && size_ + n <= capacity_;
		return ok_;
	}

	char *data_;
	size_t capacity_;
	size_t size_ = 0;
	bool ok_ = true;
};

// A message as one bundle element: address, type tags, then the arguments.
template <typename Args>
void message(OscWriter &w, std::string_view address, std::string_view tags, Args &&args)
{
	const size_t at = w.beginElement();
	w.string(address);
	w.string(tags);
	args(w);
	w.endElement(at);
}

// "HOST:PORT", the host optionally in brackets (IPv6).
bool splitDestination(const std::string &destination, std::string &host, std::string &port)
{
	const size_t colon = destination.rfind(':');
	if (colon == std::string::npos || colon == 0 || colon + 1 == destination.size())
		return false;
	host = destination.substr(0, colon);
	port = destination.substr(colon + 1);
	if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
		host = host.substr(1, host.size() - 2);
	if (host.empty() || port.size() > 5)
		return false;
	int value = 0;
	for (char c : port) {
		if (c < '0' || c > '9')
			return false;
		value = value * 10 + (c - '0');
	}
	return value >= 1 && value <= 65535;
}

} // namespace

Result<std::unique_ptr<VmcSender>> VmcSender::open(const std::string &destination)
{
	std::string host, port;
	if (!splitDestination(destination, host, port))
		return Error(ErrorCode::InvalidArgument,
		             "VMC destination '" + destination +
		                     "': expected HOST:PORT with a port from 1 to 65535");
	addrinfo hints{};
	hints.ai_family = AF_UNSPEC;
	hints.ai_socktype = SOCK_DGRAM;
	addrinfo *found = nullptr;
	const int rc = getaddrinfo(host.c_str(), port.c_str(), &hints, &found);
	if (rc != 0)
		return Error(ErrorCode::NotFound,
		             "VMC destination '" + destination + "': " + gai_strerror(rc));
	int fd = -1;
	int lastError = 0;
	for (addrinfo *a = found; a && fd < 0; a = a->ai_next) {
		fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
		              a->ai_protocol);
		if (fd < 0) {
			lastError = errno;
			continue;
		}
		// Connected, so that the kernel reports a refusing receiver (ICMP port
		// unreachable) on a later send.
		if (::connect(fd, a->ai_addr, a->ai_addrlen) != 0) {
			lastError = errno;
			::close(fd);
			fd = -1;
		}
	}
	freeaddrinfo(found);
	if (fd < 0)
		return Error(ErrorCode::Io,
		             "VMC destination '" + destination +
		                     "': no UDP socket: " + std::strerror(lastError));
	return std::unique_ptr<VmcSender>(new VmcSender(fd, destination));
}

VmcSender::VmcSender(int fd, std::string destination)
        : fd_(fd), destination_(std::move(destination)), buffer_(kBufferSize)
{}

VmcSender::~VmcSender()
{
	if (fd_ >= 0)
		::close(fd_);
}

bool VmcSender::serialise(const VmcFrame &frame)
{
	OscWriter w(buffer_.data(), buffer_.size());
	w.raw(std::string_view("#bundle\0", 8));
	w.int32(0); // time tag "immediately": 0x00000000 00000001
	w.int32(1);
	message(w, "/VMC/Ext/OK", ",i", [](OscWriter &o) { o.int32(1); });
	message(w, "/VMC/Ext/T", ",f",
	        [&](OscWriter &o) { o.float32(static_cast<float>(frame.seconds)); });
	message(w, "/VMC/Ext/Root/Pos", ",sfffffff", [](OscWriter &o) {
		o.string("root");
		for (float v : { 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f })
			o.float32(v);
	});
	const double half = 0.5 * frame.rollRadians;
	message(w, "/VMC/Ext/Bone/Pos", ",sfffffff", [&](OscWriter &o) {
		o.string("Head");
		for (float v : frame.headPosition)
			o.float32(v);
		o.float32(0.0f);
		o.float32(0.0f);
		o.float32(static_cast<float>(std::sin(half)));
		o.float32(static_cast<float>(std::cos(half)));
	});
	for (int i = 0; i < kNumBlendshapes; ++i) {
		const auto shape = static_cast<Blendshape>(i);
		message(w, "/VMC/Ext/Blend/Val", ",sf", [&](OscWriter &o) {
			o.string(blendshapeName(shape));
			o.float32(frame.blendshapes[shape]);
		});
	}
	message(w, "/VMC/Ext/Blend/Apply", ",", [](OscWriter &) {});
	size_ = w.size();
	return w.ok();
}

bool VmcSender::send(const VmcFrame &frame)
{
	if (!serialise(frame)) {
		++failed_;
		lastErrno_ = EMSGSIZE;
		return false;
	}
	const ssize_t n = ::send(fd_, buffer_.data(), size_, MSG_DONTWAIT | MSG_NOSIGNAL);
	if (n != static_cast<ssize_t>(size_)) {
		const int err = n < 0 ? errno : EMSGSIZE;
		// Say so once per kind of fault (a refused receiver fails every other
		// send, the kernel reporting its refusal on the next one), and then
		// every thousandth failure, not once a frame.
		if (err != loggedErrno_ || failed_ % 1000 == 0) {
			TH_LOG(VmcSender, Warning)
			        << destination_ << ": a bundle was not sent: " << std::strerror(err)
			        << " (" << failed_ + 1 << " so far)";
			loggedErrno_ = err;
		}
		lastErrno_ = err;
		++failed_;
		return false;
	}
	lastErrno_ = 0;
	++sent_;
	return true;
}

} // namespace th
