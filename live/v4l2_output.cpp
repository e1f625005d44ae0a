#include "live/v4l2_output.h"

#include <cerrno>
#include <cmath>
#include <cstring>

#include <fcntl.h>
#include <linux/videodev2.h>

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(V4l2Output)

namespace {

constexpr int kMaxSide = 16384;
constexpr const char *kLoopbackHint =
        "is v4l2loopback loaded? `modprobe v4l2loopback exclusive_caps=1`";

std::string fourccName(uint32_t f)
{
	std::string s(4, ' ');
	for (int i = 0; i < 4; i++)
		s[static_cast<size_t>(i)] = static_cast<char>((f >> (8 * i)) & 0xff);
	return s;
}

std::string cString(const uint8_t *s, size_t n)
{
	return std::string(reinterpret_cast<const char *>(s),
	                   strnlen(reinterpret_cast<const char *>(s), n));
}

bool isLossErrno(int e)
{
	return e == ENODEV || e == ENXIO;
}

uint8_t clip(int v)
{
	return static_cast<uint8_t>(v < 0 ? 0 : v > 255 ? 255 : v);
}

} // namespace

// OpenCV 4.6 (Debian 12) converts YUY2 to BGR but has no BGR to YUY2 code, so
// this is the BT.601 limited-range matrix in 8-bit fixed point (the integer
// form of Rec. 601 that most converters use); each pair of pixels shares the
// chroma of their mean colour.
void bgrToYuyv(const cv::Mat &bgr, uint8_t *out, size_t bytesPerLine)
{
	for (int r = 0; r < bgr.rows; r++) {
		const uint8_t *p = bgr.ptr<uint8_t>(r);
		uint8_t *o = out + static_cast<size_t>(r) * bytesPerLine;
		for (int c = 0; c + 1 < bgr.cols; c += 2, p += 6, o += 4) {
			const int b0 = p[0], g0 = p[1], r0 = p[2];
			const int b1 = p[3], g1 = p[4], r1 = p[5];
			const int b = b0 + b1, g = g0 + g1, rr = r0 + r1;
			o[0] = clip(((66 * r0 + 129 * g0 + 25 * b0 + 128) >> 8) + 16);
			o[1] = clip(((-38 * rr - 74 * g + 112 * b + 256) >> 9) + 128);
			o[2] = clip(((66 * r1 + 129 * g1 + 25 * b1 + 128) >> 8) + 16);
			o[3] = clip(((112 * rr - 94 * g - 18 * b + 256) >> 9) + 128);
		}
	}
}

V4l2Output::V4l2Output(V4l2Device &device, std::string path, int fd)
        : device_(device), path_(std::move(path)), fd_(fd)
{}

V4l2Output::~V4l2Output()
{
	if (fd_ >= 0)
		device_.close(fd_);
}

Result<std::unique_ptr<V4l2Output>> V4l2Output::open(V4l2Device &device, const std::string &path,
                                                     int width, int height, double fps)
{
	if (width <= 0 || height <= 0 || width > kMaxSide || height > kMaxSide || width % 2 != 0)
		return Error{ ErrorCode::InvalidArgument,
			      path + ": a YUYV output needs an even width and a size from 2x1 to " +
			              std::to_string(kMaxSide) + "x" + std::to_string(kMaxSide) +
			              " (asked " + std::to_string(width) + "x" +
			              std::to_string(height) + ")" };
	if (!(fps > 0) || !std::isfinite(fps))
		return Error{ ErrorCode::InvalidArgument,
			      path + ": the frame rate must be positive (asked " +
			              std::to_string(fps) + ")" };
	const int fd = device.open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
	if (fd < 0) {
		const int e = errno;
		if (e == ENOENT || e == ENODEV || e == ENXIO)
			return Error{ ErrorCode::NotFound, path + ": no such device (" +
				                                   std::strerror(e) + "; " +
				                                   kLoopbackHint + ")" };
		return Error{ ErrorCode::Io, path + ": cannot open: " + std::strerror(e) };
	}
	std::unique_ptr<V4l2Output> out(new V4l2Output(device, path, fd));
	if (Status s = out->negotiate(width, height, fps); !s)
		return s.error();
	return out;
}

Result<std::unique_ptr<V4l2Output>> V4l2Output::open(const std::string &path, int width, int height,
                                                     double fps)
{
	return open(kernelV4l2Device(), path, width, height, fps);
}

// QUERYCAP, then S_FMT for YUYV at the size (which must be granted exactly:
// the frames come at a fixed size), then S_PARM for the rate.
Status V4l2Output::negotiate(int width, int height, double fps)
{
	auto failErrno = [&](const char *call) {
		const int e = errno;
		return Error{ isLossErrno(e) ? ErrorCode::DeviceLost : ErrorCode::Device,
			      path_ + ": " + call + ": " + std::strerror(e) };
	};

	v4l2_capability cap{};
	if (device_.ioctl(fd_, VIDIOC_QUERYCAP, &cap) != 0) {
		const int e = errno;
		return Error{ isLossErrno(e) ? ErrorCode::DeviceLost : ErrorCode::Unsupported,
			      path_ + " is not a V4L2 device (QUERYCAP: " + std::strerror(e) +
			              ")" };
	}
	const uint32_t caps =
	        (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
	const std::string card = cString(cap.card, sizeof(cap.card));
	if (!(caps & V4L2_CAP_VIDEO_OUTPUT))
		return Error{ ErrorCode::Unsupported,
			      path_ + " (" + card + ") is not a video output device (" +
			              kLoopbackHint +
			              "; with exclusive_caps=1 it is an output only while no other "
			              "program writes to it)" };
	if (!(caps & V4L2_CAP_READWRITE))
		return Error{ ErrorCode::Unsupported,
			      path_ + " (" + card + ") does not take frames by write()" };

	v4l2_format fmt{};
	fmt.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
	fmt.fmt.pix.width = static_cast<uint32_t>(width);
	fmt.fmt.pix.height = static_cast<uint32_t>(height);
	fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
	fmt.fmt.pix.field = V4L2_FIELD_NONE;
	fmt.fmt.pix.bytesperline = static_cast<uint32_t>(width) * 2;
	fmt.fmt.pix.sizeimage = fmt.fmt.pix.bytesperline * static_cast<uint32_t>(height);
	fmt.fmt.pix.colorspace = V4L2_COLORSPACE_SMPTE170M;
	if (device_.ioctl(fd_, VIDIOC_S_FMT, &fmt) != 0)
		return failErrno("S_FMT");
	const v4l2_pix_format &pix = fmt.fmt.pix;
	const size_t minLine = static_cast<size_t>(width) * 2;
	const size_t line = pix.bytesperline == 0 ? minLine : pix.bytesperline;
	if (pix.pixelformat != V4L2_PIX_FMT_YUYV || pix.width != static_cast<uint32_t>(width) ||
	    pix.height != static_cast<uint32_t>(height) || line < minLine || line > minLine * 2 ||
	    pix.sizeimage < line * static_cast<size_t>(height))
		return Error{ ErrorCode::Unsupported,
			      path_ + ": asked for YUYV " + std::to_string(width) + "x" +
			              std::to_string(height) + ", the driver granted " +
			              fourccName(pix.pixelformat) + " " +
			              std::to_string(pix.width) + "x" + std::to_string(pix.height) +
			              " (" + std::to_string(pix.bytesperline) + " bytes a line, " +
			              std::to_string(pix.sizeimage) + " an image)" };
	width_ = width;
	height_ = height;
	bytesPerLine_ = line;
	frame_.assign(line * static_cast<size_t>(height), 0);

	fps_ = fps;
	v4l2_streamparm parm{};
	parm.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
	parm.parm.output.timeperframe.numerator = 1000;
	parm.parm.output.timeperframe.denominator = static_cast<uint32_t>(std::lround(fps * 1000));
	if (device_.ioctl(fd_, VIDIOC_S_PARM, &parm) != 0)
		TH_LOG(V4l2Output, Warning)
		        << path_ << ": the driver does not take a frame rate (S_PARM: "
		        << std::strerror(errno) << "); readers may assume another";
	else if (const v4l2_fract &t = parm.parm.output.timeperframe;
	         t.numerator > 0 && t.denominator > 0)
		fps_ = static_cast<double>(t.denominator) / t.numerator;

	TH_LOG(V4l2Output, Info) << path_ << " (" << card << "): writing YUYV " << width_ << "x"
	                         << height_ << " at " << fps_ << " fps";
	return {};
}

Status V4l2Output::write(const cv::Mat &bgr)
{
	if (bgr.type() != CV_8UC3 || bgr.cols != width_ || bgr.rows != height_)
		return Error{ ErrorCode::InvalidArgument,
			      path_ + ": a frame must be BGR (CV_8UC3) " + std::to_string(width_) +
			              "x" + std::to_string(height_) + ", got type " +
			              std::to_string(bgr.type()) + " " + std::to_string(bgr.cols) +
			              "x" + std::to_string(bgr.rows) };
	bgrToYuyv(bgr, frame_.data(), bytesPerLine_);
	const ssize_t n = device_.write(fd_, frame_.data(), frame_.size());
	if (n < 0) {
		const int e = errno;
		if (e == EAGAIN || e == EWOULDBLOCK) {
			if (skipped_++ == 0)
				TH_LOG(V4l2Output, Info)
				        << path_ << ": the device takes no frame now; skipping "
				        << "frames until it does";
			return {};
		}
		if (isLossErrno(e))
			return Error{ ErrorCode::DeviceLost,
				      path_ + ": the device is gone (write: " + std::strerror(e) +
				              ")" };
		return Error{ ErrorCode::Io, path_ + ": write: " + std::strerror(e) };
	}
	if (static_cast<size_t>(n) != frame_.size())
		return Error{ ErrorCode::Io,
			      path_ + ": short write: the device took " + std::to_string(n) +
			              " of " + std::to_string(frame_.size()) +
			              " bytes (its buffers are smaller than a frame)" };
	written_++;
	return {};
}

} // namespace th
