#include "capture/v4l2_frame_source.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <mutex>

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include "capture/source_factory.h"
#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(V4l2)

namespace {

int64_t monotonicNs()
{
	timespec ts{};
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return int64_t{ ts.tv_sec } * 1000000000 + ts.tv_nsec;
}

std::string fourccName(uint32_t f)
{
	std::string s(4, ' ');
	for (int i = 0; i < 4; i++)
		s[static_cast<size_t>(i)] = static_cast<char>((f >> (8 * i)) & 0xff);
	while (!s.empty() && s.back() == ' ')
		s.pop_back();
	return s;
}

uint32_t fourccCode(const std::string &s)
{
	uint32_t f = 0;
	for (size_t i = 0; i < 4; i++)
		f |= uint32_t{ static_cast<uint8_t>(i < s.size() ? s[i] : ' ') } << (8 * i);
	return f;
}

std::string cString(const uint8_t *s, size_t n)
{
	return std::string(reinterpret_cast<const char *>(s),
	                   strnlen(reinterpret_cast<const char *>(s), n));
}

double fractionFps(const v4l2_fract &interval)
{
	return interval.numerator == 0 ? 0 : double(interval.denominator) / interval.numerator;
}

// ENUM_FMT: the fourccs a capture device offers.
std::vector<std::pair<uint32_t, std::string>> enumFormats(V4l2Device &dev, int fd)
{
	std::vector<std::pair<uint32_t, std::string>> out;
	for (uint32_t i = 0; i < 64; i++) {
		v4l2_fmtdesc d{};
		d.index = i;
		d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		if (dev.ioctl(fd, VIDIOC_ENUM_FMT, &d) != 0)
			break;
		out.emplace_back(d.pixelformat, cString(d.description, sizeof(d.description)));
	}
	return out;
}

// ENUM_FRAMESIZES: discrete sizes, or a stepwise range as its two ends plus
// its step (returned in `step`, zero for discrete).
struct SizeRange {
	std::vector<std::pair<int, int>> discrete;
	bool stepwise = false;
	v4l2_frmsize_stepwise range{};
};

SizeRange enumSizes(V4l2Device &dev, int fd, uint32_t fourcc)
{
	SizeRange out;
	for (uint32_t i = 0; i < 256; i++) {
		v4l2_frmsizeenum e{};
		e.index = i;
		e.pixel_format = fourcc;
		if (dev.ioctl(fd, VIDIOC_ENUM_FRAMESIZES, &e) != 0)
			break;
		if (e.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
			out.discrete.emplace_back(e.discrete.width, e.discrete.height);
		} else {
			out.stepwise = true;
			out.range = e.stepwise;
			break;
		}
	}
	return out;
}

struct IntervalRange {
	std::vector<double> discrete; // fps
	bool stepwise = false;
	double minFps = 0, maxFps = 0;
};

IntervalRange enumIntervals(V4l2Device &dev, int fd, uint32_t fourcc, int w, int h)
{
	IntervalRange out;
	for (uint32_t i = 0; i < 256; i++) {
		v4l2_frmivalenum e{};
		e.index = i;
		e.pixel_format = fourcc;
		e.width = static_cast<uint32_t>(w);
		e.height = static_cast<uint32_t>(h);
		if (dev.ioctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &e) != 0)
			break;
		if (e.type == V4L2_FRMIVAL_TYPE_DISCRETE) {
			out.discrete.push_back(fractionFps(e.discrete));
		} else {
			out.stepwise = true;
			// The longest interval is the lowest rate.
			out.minFps = fractionFps(e.stepwise.max);
			out.maxFps = fractionFps(e.stepwise.min);
			break;
		}
	}
	return out;
}

std::pair<int, int> nearestSize(const SizeRange &sizes, int w, int h)
{
	if (sizes.stepwise) {
		auto snap = [](int v, uint32_t lo, uint32_t hi, uint32_t step) {
			const int64_t c = std::clamp<int64_t>(v, lo, hi);
			const int64_t s = std::max<uint32_t>(step, 1);
			const int64_t top =
			        hi - (int64_t{ hi } - lo) % s; // the largest size on the grid
			return static_cast<int>(
			        std::min<int64_t>(lo + (c - lo + s / 2) / s * s, top));
		};
		return { snap(w, sizes.range.min_width, sizes.range.max_width,
			      sizes.range.step_width),
			 snap(h, sizes.range.min_height, sizes.range.max_height,
			      sizes.range.step_height) };
	}
	if (sizes.discrete.empty())
		return { w, h };
	// Nearest in pixel count first, then in shape.
	auto cost = [&](const std::pair<int, int> &s) {
		const double area =
		        std::abs(std::log(double(s.first) * s.second / (double(w) * h)));
		const double aspect = std::abs(std::log(double(s.first) / s.second * h / w));
		return area + 0.5 * aspect;
	};
	return *std::min_element(sizes.discrete.begin(), sizes.discrete.end(),
	                         [&](const auto &a, const auto &b) { return cost(a) < cost(b); });
}

double nearestFps(const IntervalRange &rates, double fps)
{
	if (rates.stepwise)
		return std::clamp(fps, rates.minFps, rates.maxFps);
	if (rates.discrete.empty())
		return fps;
	return *std::min_element(
	        rates.discrete.begin(), rates.discrete.end(),
	        [&](double a, double b) { return std::abs(a - fps) < std::abs(b - fps); });
}

bool isLossErrno(int e)
{
	return e == ENODEV || e == ENXIO || e == EBADF;
}

// Control-block storage for the frame handles, recycled so that handing out a
// frame allocates nothing once the pool has reached the number in flight. It
// is process-wide and never shrinks: a handle may outlive its source.
class HandlePool
{
public:
	static HandlePool &instance()
	{
		static HandlePool *pool =
		        new HandlePool; // never destroyed: handles may outlive main
		return *pool;
	}
	void *take(size_t size)
	{
		std::lock_guard lock(mutex_);
		if (size <= kBlock && !free_.empty()) {
			void *p = free_.back();
			free_.pop_back();
			return p;
		}
		return ::operator new(std::max(size, kBlock));
	}
	void give(void *p, size_t size)
	{
		if (size > kBlock) {
			::operator delete(p);
			return;
		}
		std::lock_guard lock(mutex_);
		free_.push_back(p);
	}

private:
	static constexpr size_t kBlock = 128;
	std::mutex mutex_;
	std::vector<void *> free_;
};

template <typename T>
struct PoolAllocator {
	using value_type = T;
	PoolAllocator() = default;
	template <typename U>
	PoolAllocator(const PoolAllocator<U> &)
	{}
	T *allocate(size_t n)
	{
		return static_cast<T *>(HandlePool::instance().take(n * sizeof(T)));
	}
	void deallocate(T *p, size_t n) { HandlePool::instance().give(p, n * sizeof(T)); }
	template <typename U>
	bool operator==(const PoolAllocator<U> &) const
	{
		return true;
	}
};

} // namespace

// One streaming session on one open descriptor: its mapped buffers, shared by
// the source and every frame handed out, so that the last of them unmaps.
struct V4l2FrameSource::Stream {
	struct Buffer : FrameBuffer {
		uint8_t *data = nullptr;
		size_t length = 0;
		size_t used = 0;
		std::span<const uint8_t> bytes() const override { return { data, used }; }
	};

	Stream(V4l2Device &d, int f) : device(d), fd(f) {}
	~Stream()
	{
		for (Buffer &b : buffers)
			if (b.data)
				device.munmap(b.data, b.length);
		device.close(fd);
	}

	// A released frame's buffer goes back to the driver while streaming.
	void requeue(uint32_t index)
	{
		std::lock_guard lock(mutex);
		if (!active)
			return;
		v4l2_buffer b{};
		b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		b.memory = V4L2_MEMORY_MMAP;
		b.index = index;
		if (device.ioctl(fd, VIDIOC_QBUF, &b) != 0)
			TH_LOG(V4l2, Debug) << "QBUF " << index << ": " << std::strerror(errno);
	}

	void stop()
	{
		std::lock_guard lock(mutex);
		if (!active)
			return;
		active = false;
		int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		device.ioctl(fd, VIDIOC_STREAMOFF, &type);
	}

	V4l2Device &device;
	int fd;
	std::vector<Buffer> buffers;
	std::mutex mutex;
	bool active = false;
};

namespace {

struct Requeue {
	std::shared_ptr<V4l2FrameSource::Stream> stream;
	uint32_t index;
	void operator()(const FrameBuffer *) const { stream->requeue(index); }
};

} // namespace

Result<V4l2Options> v4l2OptionsFromUri(const SourceUri &uri)
{
	if (Status s = uri.checkQueryKeys({ "width", "height", "fps", "format", "buffers",
	                                    "lock_exposure", "timeout_ms" });
	    !s)
		return s.error();
	V4l2Options o;
	auto w = uri.queryInt("width", o.width, 16, 16384);
	auto h = uri.queryInt("height", o.height, 16, 16384);
	auto fps = uri.queryNumber("fps", o.fps, 0.1, 1000);
	auto buffers = uri.queryInt("buffers", o.buffers, 4, 32);
	auto lock = uri.queryNumber("lock_exposure", o.lockExposureSeconds, 0, 3600);
	auto timeout = uri.queryInt("timeout_ms", o.timeoutMs, 1, 600000);
	for (const Error *e :
	     { w ? nullptr : &w.error(), h ? nullptr : &h.error(), fps ? nullptr : &fps.error(),
	       buffers ? nullptr : &buffers.error(), lock ? nullptr : &lock.error(),
	       timeout ? nullptr : &timeout.error() })
		if (e)
			return *e;
	o.width = static_cast<int>(*w);
	o.height = static_cast<int>(*h);
	o.fps = *fps;
	o.buffers = static_cast<int>(*buffers);
	o.lockExposureSeconds = uri.query.count("lock_exposure") ? *lock : -1;
	o.timeoutMs = static_cast<int>(*timeout);
	o.pixelFormat = uri.queryString("format", o.pixelFormat);
	std::transform(o.pixelFormat.begin(), o.pixelFormat.end(), o.pixelFormat.begin(),
	               [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
	if (o.pixelFormat != "MJPG" && o.pixelFormat != "YUYV" && o.pixelFormat != "NV12")
		return Error{ ErrorCode::InvalidArgument, uri.text + ": format=" + o.pixelFormat +
			                                          " is not MJPG, YUYV or NV12" };
	return o;
}

V4l2FrameSource::V4l2FrameSource(V4l2Device &device, std::string path, V4l2Options options,
                                 std::string uri, int wakeFd)
        : device_(device), path_(std::move(path)), options_(std::move(options)),
          uri_(std::move(uri)), wakeFd_(wakeFd)
{}

V4l2FrameSource::~V4l2FrameSource()
{
	if (stream_)
		stream_->stop();
	stream_.reset();
	::close(wakeFd_);
}

Result<std::unique_ptr<V4l2FrameSource>> V4l2FrameSource::open(V4l2Device &device,
                                                               const std::string &path,
                                                               const V4l2Options &options,
                                                               const std::string &uri)
{
	const std::string name = uri.empty() ? "v4l2:" + path : uri;
	if (options.pixelFormat != "MJPG" && options.pixelFormat != "YUYV" &&
	    options.pixelFormat != "NV12")
		return Error{ ErrorCode::InvalidArgument, name + ": pixel format " +
			                                          options.pixelFormat +
			                                          " is not MJPG, YUYV or NV12" };
	if (options.buffers < 4 || options.width <= 0 || options.height <= 0 || options.fps <= 0)
		return Error{ ErrorCode::InvalidArgument,
			      name + ": needs at least 4 buffers and a positive size and rate" };
	const int wake = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
	if (wake < 0)
		return Error{ ErrorCode::Io, name + ": eventfd: " + std::strerror(errno) };
	std::unique_ptr<V4l2FrameSource> s(new V4l2FrameSource(device, path, options, name, wake));
	if (Status st = s->start(); !st)
		return st.error();
	return s;
}

Result<std::unique_ptr<FrameSource>> V4l2FrameSource::openUri(const SourceUri &uri)
{
	Result<V4l2Options> options = v4l2OptionsFromUri(uri);
	if (!options)
		return options.error();
	auto s = open(kernelV4l2Device(), uri.path, *options, uri.text);
	if (!s)
		return s.error();
	return std::unique_ptr<FrameSource>(std::move(*s));
}

// Opens the node, checks it can capture and stream, negotiates the format and
// rate, maps the buffers and starts streaming.
Status V4l2FrameSource::start()
{
	const int fd = device_.open(path_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
	if (fd < 0) {
		const int e = errno;
		const ErrorCode code = e == ENOENT || e == ENODEV || e == ENXIO
		                               ? ErrorCode::NotFound
		                               : ErrorCode::Io;
		return Error{ code, uri_ + ": cannot open " + path_ + ": " + std::strerror(e) };
	}
	auto stream = std::make_shared<Stream>(device_, fd);
	auto fail = [&](ErrorCode code, const std::string &what) {
		const int e = errno;
		if (isLossErrno(e))
			code = ErrorCode::DeviceLost;
		return Error{ code, uri_ + ": " + what };
	};
	auto failErrno = [&](const char *call) {
		const int e = errno;
		return Error{ isLossErrno(e) ? ErrorCode::DeviceLost : ErrorCode::Device,
			      uri_ + ": " + call + ": " + std::strerror(e) };
	};

	v4l2_capability cap{};
	if (device_.ioctl(fd, VIDIOC_QUERYCAP, &cap) != 0)
		return fail(ErrorCode::Unsupported, path_ + " is not a V4L2 device (QUERYCAP: " +
		                                            std::strerror(errno) + ")");
	const uint32_t caps =
	        (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
	if (!(caps & V4L2_CAP_VIDEO_CAPTURE))
		return Error{ ErrorCode::Unsupported, uri_ + ": " + path_ + " (" +
			                                      cString(cap.card, sizeof(cap.card)) +
			                                      ") is not a video capture device" };
	if (!(caps & V4L2_CAP_STREAMING))
		return Error{ ErrorCode::Unsupported,
			      uri_ + ": " + path_ + " cannot stream (no mmap I/O)" };

	const uint32_t want = fourccCode(options_.pixelFormat);
	const auto formats = enumFormats(device_, fd);
	if (std::none_of(formats.begin(), formats.end(),
	                 [&](auto &f) { return f.first == want; })) {
		std::string list;
		for (const auto &f : formats)
			list += (list.empty() ? "" : ", ") + fourccName(f.first);
		return Error{ ErrorCode::Unsupported,
			      uri_ + ": " + path_ + " does not offer " + options_.pixelFormat +
			              " (offers: " + (list.empty() ? "none" : list) + ")" };
	}
	const auto [w, h] =
	        nearestSize(enumSizes(device_, fd, want), options_.width, options_.height);

	v4l2_format fmt{};
	fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	fmt.fmt.pix.width = static_cast<uint32_t>(w);
	fmt.fmt.pix.height = static_cast<uint32_t>(h);
	fmt.fmt.pix.pixelformat = want;
	fmt.fmt.pix.field = V4L2_FIELD_NONE;
	if (device_.ioctl(fd, VIDIOC_S_FMT, &fmt) != 0)
		return failErrno("S_FMT");
	if (fmt.fmt.pix.pixelformat != want)
		return Error{ ErrorCode::Unsupported, uri_ + ": asked for " + options_.pixelFormat +
			                                      ", the driver set " +
			                                      fourccName(fmt.fmt.pix.pixelformat) };
	format_.width = static_cast<int>(fmt.fmt.pix.width);
	format_.height = static_cast<int>(fmt.fmt.pix.height);
	format_.pixelFormat = options_.pixelFormat;
	bytesPerLine_ = static_cast<int>(fmt.fmt.pix.bytesperline);
	if (format_.width <= 0 || format_.height <= 0 || fmt.fmt.pix.sizeimage == 0)
		return Error{ ErrorCode::Device, uri_ + ": the driver granted an empty format" };

	const double fps = nearestFps(
	        enumIntervals(device_, fd, want, format_.width, format_.height), options_.fps);
	v4l2_streamparm parm{};
	parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	format_.fps = fps;
	if (device_.ioctl(fd, VIDIOC_G_PARM, &parm) == 0 &&
	    (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
		parm.parm.capture.timeperframe.numerator = 1000;
		parm.parm.capture.timeperframe.denominator =
		        static_cast<uint32_t>(std::lround(fps * 1000));
		if (device_.ioctl(fd, VIDIOC_S_PARM, &parm) != 0)
			return failErrno("S_PARM");
		if (const double granted = fractionFps(parm.parm.capture.timeperframe); granted > 0)
			format_.fps = granted;
	} else {
		TH_LOG(V4l2, Warning) << uri_ << ": the driver does not set a frame rate";
	}

	v4l2_requestbuffers req{};
	req.count = static_cast<uint32_t>(options_.buffers);
	req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	req.memory = V4L2_MEMORY_MMAP;
	if (device_.ioctl(fd, VIDIOC_REQBUFS, &req) != 0)
		return failErrno("REQBUFS");
	if (req.count < 2)
		return Error{ ErrorCode::Device, uri_ + ": the driver granted " +
			                                 std::to_string(req.count) + " buffers" };
	stream->buffers.resize(req.count);
	for (uint32_t i = 0; i < req.count; i++) {
		v4l2_buffer b{};
		b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		b.memory = V4L2_MEMORY_MMAP;
		b.index = i;
		if (device_.ioctl(fd, VIDIOC_QUERYBUF, &b) != 0)
			return failErrno("QUERYBUF");
		void *p = device_.mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd,
		                       static_cast<off_t>(b.m.offset));
		if (p == MAP_FAILED)
			return failErrno("mmap");
		stream->buffers[i].data = static_cast<uint8_t *>(p);
		stream->buffers[i].length = b.length;
		if (device_.ioctl(fd, VIDIOC_QBUF, &b) != 0)
			return failErrno("QBUF");
	}
	int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	if (device_.ioctl(fd, VIDIOC_STREAMON, &type) != 0)
		return failErrno("STREAMON");
	stream->active = true;

	TH_LOG(V4l2, Info) << uri_ << ": " << cString(cap.card, sizeof(cap.card)) << " granted "
	                   << format_.pixelFormat << " " << format_.width << "x" << format_.height
	                   << " at " << format_.fps << " fps with " << req.count
	                   << " buffers (asked " << options_.width << "x" << options_.height
	                   << " at " << options_.fps << " fps, " << options_.buffers << " buffers)";
	if (stream_)
		stream_->stop();
	stream_ = std::move(stream);
	lost_ = false;
	lastSequence_ = -1;
	return {};
}

Error V4l2FrameSource::lost(const std::string &what)
{
	if (!lost_) {
		lost_ = true;
		stats_.deviceLosses++;
		TH_LOG(V4l2, Warning) << uri_ << ": device lost (" << what << ")";
	}
	if (stream_)
		stream_->stop();
	return Error{ ErrorCode::DeviceLost, uri_ + ": device lost (" + what + ")" };
}

void V4l2FrameSource::interrupt()
{
	const uint64_t one = 1;
	[[maybe_unused]] ssize_t n = ::write(wakeFd_, &one, sizeof(one));
}

Result<CapturedFrame> V4l2FrameSource::grab(int timeoutMs)
{
	if (lost_)
		return Error{ ErrorCode::DeviceLost, uri_ + ": device lost; reopen it" };
	if (timeoutMs < 0)
		timeoutMs = options_.timeoutMs;
	const int64_t deadline = monotonicNs() + int64_t{ timeoutMs } * 1000000;
	Stream &s = *stream_;
	for (;;) {
		pollfd fds[2] = { { s.fd, POLLIN, 0 }, { wakeFd_, POLLIN, 0 } };
		const int64_t left = (deadline - monotonicNs() + 999999) / 1000000;
		const int r = device_.poll(fds, 2, static_cast<int>(std::max<int64_t>(left, 0)));
		if (r < 0) {
			if (errno == EINTR)
				continue;
			return lost(std::string("poll: ") + std::strerror(errno));
		}
		if (fds[1].revents & POLLIN) {
			uint64_t count = 0;
			[[maybe_unused]] ssize_t n = ::read(wakeFd_, &count, sizeof(count));
			stats_.timeouts++;
			return Error{ ErrorCode::Timeout, uri_ + ": interrupted" };
		}
		if (r == 0) {
			stats_.timeouts++;
			return Error{ ErrorCode::Timeout,
				      uri_ + ": no frame in " + std::to_string(timeoutMs) + " ms" };
		}
		if (fds[0].revents & (POLLERR | POLLHUP | POLLNVAL))
			return lost("poll reported an error on the device");
		if (!(fds[0].revents & POLLIN))
			continue;

		v4l2_buffer b{};
		b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		b.memory = V4L2_MEMORY_MMAP;
		int dq;
		{
			std::lock_guard lock(s.mutex);
			dq = device_.ioctl(s.fd, VIDIOC_DQBUF, &b);
		}
		if (dq != 0) {
			const int e = errno;
			if (e == EAGAIN || e == EINTR)
				continue;
			if (isLossErrno(e))
				return lost(std::string("DQBUF: ") + std::strerror(e));
			// EIO: the driver lost a buffer; the stream carries on.
			stats_.corruptBuffers++;
			return Error{ ErrorCode::Transient, uri_ + ": DQBUF: " + std::strerror(e) };
		}
		if (b.index >= s.buffers.size()) {
			return Error{ ErrorCode::Device, uri_ + ": the driver returned buffer " +
				                                 std::to_string(b.index) + " of " +
				                                 std::to_string(s.buffers.size()) };
		}
		const int64_t sequence = b.sequence;
		if (lastSequence_ >= 0 && sequence > lastSequence_ + 1)
			stats_.droppedFrames += sequence - lastSequence_ - 1;
		lastSequence_ = sequence;
		Stream::Buffer &buf = s.buffers[b.index];
		if ((b.flags & V4L2_BUF_FLAG_ERROR) || b.bytesused > buf.length ||
		    (b.bytesused == 0 && format_.pixelFormat == "MJPG")) {
			stats_.corruptBuffers++;
			s.requeue(b.index);
			return Error{ ErrorCode::Transient, uri_ + ": the driver flagged frame " +
				                                    std::to_string(sequence) +
				                                    " as bad" };
		}
		buf.used = b.bytesused ? b.bytesused : buf.length;

		CapturedFrame out;
		out.buffer = std::shared_ptr<const FrameBuffer>(&buf, Requeue{ stream_, b.index },
		                                                PoolAllocator<FrameBuffer>());
		out.width = format_.width;
		out.height = format_.height;
		out.pixelFormat = format_.pixelFormat;
		out.bytesPerLine = bytesPerLine_;
		out.sequence = sequence;
		out.index = delivered_++;
		out.discontinuity = discontinuity_;
		discontinuity_ = false;
		if ((b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC)
			out.timestampNs = int64_t{ b.timestamp.tv_sec } * 1000000000 +
			                  int64_t{ b.timestamp.tv_usec } * 1000;
		else
			out.timestampNs =
			        monotonicNs(); // the driver gives no usable time: ours at dequeue
		out.clock = FrameClock::Monotonic;
		stats_.frames++;

		if (firstTimestampNs_ < 0)
			firstTimestampNs_ = out.timestampNs;
		if (options_.lockExposureSeconds >= 0 && !stats_.exposureLocked &&
		    out.timestampNs - firstTimestampNs_ >=
		            static_cast<int64_t>(options_.lockExposureSeconds * 1e9)) {
			if (Status st = lockExposure(); !st)
				TH_LOG(V4l2, Warning) << st.error().message();
		}
		return out;
	}
}

namespace {

struct AutoControl {
	uint32_t autoId;
	int32_t manual; // the auto control's "off" value
	uint32_t valueId;
	const char *name;
};

constexpr AutoControl kAutoControls[] = {
	{ V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL, V4L2_CID_EXPOSURE_ABSOLUTE, "exposure" },
	{ V4L2_CID_AUTOGAIN, 0, V4L2_CID_GAIN, "gain" },
	{ V4L2_CID_AUTO_WHITE_BALANCE, 0, V4L2_CID_WHITE_BALANCE_TEMPERATURE, "white balance" },
};

} // namespace

// Reads what the automatic controls settled on, turns them off and writes the
// values back, so the picture stays as it was when the lock was taken.
Status V4l2FrameSource::lockExposure()
{
	stats_.exposureLocked = true;
	lockedControls_.clear();
	std::string locked, skipped;
	for (const AutoControl &c : kAutoControls) {
		v4l2_control value{ c.valueId, 0 };
		v4l2_control off{ c.autoId, c.manual };
		if (device_.ioctl(stream_->fd, VIDIOC_G_CTRL, &value) != 0 ||
		    device_.ioctl(stream_->fd, VIDIOC_S_CTRL, &off) != 0 ||
		    device_.ioctl(stream_->fd, VIDIOC_S_CTRL, &value) != 0) {
			skipped += (skipped.empty() ? "" : ", ") + std::string(c.name) + " (" +
			           std::strerror(errno) + ")";
			continue;
		}
		lockedControls_.emplace_back(c.autoId, c.manual);
		lockedControls_.emplace_back(c.valueId, value.value);
		locked += (locked.empty() ? "" : ", ") + std::string(c.name) + "=" +
		          std::to_string(value.value);
	}
	TH_LOG(V4l2, Info) << uri_ << ": locked " << (locked.empty() ? "nothing" : locked)
	                   << (skipped.empty() ? "" : "; cannot lock " + skipped);
	if (locked.empty())
		return Error{ ErrorCode::Unsupported,
			      uri_ + ": no exposure, gain or white balance control to lock" };
	return {};
}

Status V4l2FrameSource::restoreLockedControls()
{
	for (auto [id, value] : lockedControls_) {
		v4l2_control c{ id, value };
		if (device_.ioctl(stream_->fd, VIDIOC_S_CTRL, &c) != 0)
			return Error{ ErrorCode::Device,
				      uri_ + ": cannot restore the locked controls: " +
				              std::strerror(errno) };
	}
	return {};
}

Status V4l2FrameSource::reopen(int timeoutMs)
{
	if (!lost_)
		return {};
	const int64_t deadline = monotonicNs() + int64_t{ timeoutMs } * 1000000;
	int backoffMs = 10;
	for (;;) {
		Status st = start();
		if (st) {
			stats_.reopens++;
			discontinuity_ = true;
			TH_LOG(V4l2, Info) << uri_ << ": reopened";
			if (!lockedControls_.empty())
				return restoreLockedControls();
			return {};
		}
		const ErrorCode code = st.error().code();
		if (code != ErrorCode::NotFound && code != ErrorCode::DeviceLost &&
		    code != ErrorCode::Io)
			return st;
		const int64_t left = (deadline - monotonicNs()) / 1000000;
		if (left <= 0)
			return Error{ ErrorCode::DeviceLost,
				      uri_ + ": not back within " + std::to_string(timeoutMs) +
				              " ms (" + st.error().message() + ")" };
		// Sleep, but wake for interrupt().
		pollfd wake{ wakeFd_, POLLIN, 0 };
		if (::poll(&wake, 1, static_cast<int>(std::min<int64_t>(backoffMs, left))) > 0) {
			uint64_t count = 0;
			[[maybe_unused]] ssize_t n = ::read(wakeFd_, &count, sizeof(count));
			return Error{ ErrorCode::Timeout, uri_ + ": reopen interrupted" };
		}
		backoffMs = std::min(backoffMs * 2, 500);
	}
}

Result<bool> V4l2FrameSource::read(Frame &frame)
{
	// Bad frames are stepped over, but a camera that delivers nothing else
	// would keep this loop busy forever with no timeout ever firing: after a
	// second's worth of them in a row, say so.
	const int maxBadInARow = std::max(30, static_cast<int>(format_.fps));
	for (int bad = 0;; bad++) {
		if (bad >= maxBadInARow)
			return Error{ ErrorCode::Corrupt,
				      uri_ + ": " + std::to_string(bad) + " bad frames in a row" };
		Result<CapturedFrame> f = grab();
		if (!f) {
			if (f.error().code() == ErrorCode::Transient)
				continue; // counted in stats(); the next frame follows
			return f.error();
		}
		if (Status s = decoder_.decode(*f, frame.image); !s) {
			if (s.error().code() == ErrorCode::Corrupt) {
				stats_.corruptBuffers++;
				continue;
			}
			return s.error().withContext(uri_);
		}
		const std::span<const uint8_t> bytes = f->bytes();
		if (format_.pixelFormat == "MJPG")
			frame.encoded.assign(bytes.begin(), bytes.end());
		else
			frame.encoded.clear();
		frame.timestampNs = f->timestampNs;
		frame.clock = f->clock;
		frame.sequence = f->sequence;
		frame.index = f->index;
		return true;
	}
}

V4l2Stats V4l2FrameSource::stats() const
{
	V4l2Stats s;
	s.frames = stats_.frames;
	s.droppedFrames = stats_.droppedFrames;
	s.corruptBuffers = stats_.corruptBuffers;
	s.timeouts = stats_.timeouts;
	s.deviceLosses = stats_.deviceLosses;
	s.reopens = stats_.reopens;
	s.exposureLocked = stats_.exposureLocked;
	return s;
}

int V4l2FrameSource::bufferCount() const
{
	return stream_ ? static_cast<int>(stream_->buffers.size()) : 0;
}

V4l2DeviceList listV4l2Devices(V4l2Device &device, const std::vector<std::string> &paths)
{
	V4l2DeviceList out;
	for (const std::string &path : paths) {
		const int fd = device.open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
		if (fd < 0) {
			out.reason += (out.reason.empty() ? "" : "; ") + path + ": " +
			              std::strerror(errno);
			continue;
		}
		v4l2_capability cap{};
		const bool isDevice = device.ioctl(fd, VIDIOC_QUERYCAP, &cap) == 0;
		const uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps
		                                                                : cap.capabilities;
		if (!isDevice || !(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
			out.reason += (out.reason.empty() ? "" : "; ") + path +
			              (isDevice ? ": not a streaming capture device"
			                        : ": not a V4L2 device");
			device.close(fd);
			continue;
		}
		V4l2DeviceInfo info;
		info.path = path;
		info.card = cString(cap.card, sizeof(cap.card));
		info.driver = cString(cap.driver, sizeof(cap.driver));
		info.busInfo = cString(cap.bus_info, sizeof(cap.bus_info));
		for (const auto &[fourcc, description] : enumFormats(device, fd)) {
			V4l2FormatInfo f{ fourccName(fourcc), description, {} };
			const SizeRange sizes = enumSizes(device, fd, fourcc);
			std::vector<std::pair<int, int>> list = sizes.discrete;
			if (sizes.stepwise) {
				list.emplace_back(sizes.range.min_width, sizes.range.min_height);
				list.emplace_back(sizes.range.max_width, sizes.range.max_height);
			}
			for (auto [w, h] : list) {
				V4l2SizeInfo size{ w, h, {} };
				const IntervalRange rates = enumIntervals(device, fd, fourcc, w, h);
				size.fps = rates.discrete;
				if (rates.stepwise)
					size.fps = { rates.minFps, rates.maxFps };
				f.sizes.push_back(std::move(size));
			}
			info.formats.push_back(std::move(f));
		}
		device.close(fd);
		out.devices.push_back(std::move(info));
	}
	if (out.devices.empty() && out.reason.empty())
		out.reason = "no device nodes";
	return out;
}

V4l2DeviceList listV4l2Devices()
{
	std::vector<std::string> paths;
	std::error_code ec;
	for (const auto &entry : std::filesystem::directory_iterator("/dev", ec))
		if (entry.path().filename().string().rfind("video", 0) == 0)
			paths.push_back(entry.path().string());
	std::sort(paths.begin(), paths.end());
	V4l2DeviceList out = listV4l2Devices(kernelV4l2Device(), paths);
	if (paths.empty())
		out.reason = "no /dev/video* nodes (no V4L2 driver on this machine)";
	return out;
}

} // namespace th
