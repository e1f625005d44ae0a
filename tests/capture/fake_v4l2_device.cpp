#include "fake_v4l2_device.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

namespace th::test {

namespace {

int64_t nowNs()
{
	return std::chrono::duration_cast<std::chrono::nanoseconds>(
	               std::chrono::steady_clock::now().time_since_epoch())
	        .count();
}

void ycbcr(const cv::Vec3b &bgr, uint8_t &y, uint8_t &cb, uint8_t &cr)
{
	const double b = bgr[0] / 255.0, g = bgr[1] / 255.0, r = bgr[2] / 255.0;
	auto clip = [](double v) {
		return static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
	};
	y = clip(16 + 65.481 * r + 128.553 * g + 24.966 * b);
	cb = clip(128 - 37.797 * r - 74.203 * g + 112.0 * b);
	cr = clip(128 + 112.0 * r - 93.786 * g - 18.214 * b);
}

int fail(int e)
{
	errno = e;
	return -1;
}

cv::Mat patternImage(int w, int h, uint64_t index)
{
	cv::Mat img(h, w, CV_8UC3, cv::Scalar(60, 90, 120));
	const int side = std::max(4, h / 4);
	const int x = static_cast<int>((index * 7) % static_cast<uint64_t>(std::max(1, w - side)));
	cv::rectangle(img, cv::Rect(x, h / 3, side, side), cv::Scalar(240, 240, 240), cv::FILLED);
	return img;
}

} // namespace

std::vector<uint8_t> toYuyv(const cv::Mat &bgr)
{
	std::vector<uint8_t> out(static_cast<size_t>(bgr.cols * bgr.rows * 2));
	size_t o = 0;
	for (int r = 0; r < bgr.rows; r++)
		for (int c = 0; c + 1 < bgr.cols; c += 2) {
			uint8_t y0, u0, v0, y1, u1, v1;
			ycbcr(bgr.at<cv::Vec3b>(r, c), y0, u0, v0);
			ycbcr(bgr.at<cv::Vec3b>(r, c + 1), y1, u1, v1);
			out[o++] = y0;
			out[o++] = static_cast<uint8_t>((u0 + u1 + 1) / 2);
			out[o++] = y1;
			out[o++] = static_cast<uint8_t>((v0 + v1 + 1) / 2);
		}
	return out;
}

std::vector<uint8_t> toNv12(const cv::Mat &bgr)
{
	const size_t w = static_cast<size_t>(bgr.cols), h = static_cast<size_t>(bgr.rows);
	std::vector<uint8_t> out(w * h * 3 / 2);
	for (int r = 0; r < bgr.rows; r++)
		for (int c = 0; c < bgr.cols; c++) {
			uint8_t y, u, v;
			ycbcr(bgr.at<cv::Vec3b>(r, c), y, u, v);
			out[static_cast<size_t>(r) * w + static_cast<size_t>(c)] = y;
			if (r % 2 == 0 && c % 2 == 0) {
				const size_t p = w * h + static_cast<size_t>(r / 2) * w +
				                 static_cast<size_t>(c);
				out[p] = u;
				out[p + 1] = v;
			}
		}
	return out;
}

std::vector<uint8_t> toJpeg(const cv::Mat &bgr, int quality)
{
	std::vector<uint8_t> out;
	cv::imencode(".jpg", bgr, out, { cv::IMWRITE_JPEG_QUALITY, quality });
	return out;
}

FakeV4l2Device::FakeV4l2Device() : wakeFd_(eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK))
{
	const std::vector<std::pair<int, int>> sizes = { { 320, 240 },
		                                         { 640, 480 },
		                                         { 1280, 720 } };
	const std::vector<double> rates = { 15, 30, 60 };
	modes_ = { { V4L2_PIX_FMT_MJPEG, sizes, rates },
		   { V4L2_PIX_FMT_YUYV, sizes, rates },
		   { V4L2_PIX_FMT_NV12, sizes, rates } };
	resetStreamLocked();
}

FakeV4l2Device::~FakeV4l2Device()
{
	for (auto &[fd, generation] : handles_)
		::close(fd);
	releaseMemoryLocked();
	::close(wakeFd_);
}

void FakeV4l2Device::releaseMemoryLocked()
{
	// Mappings made by the backend keep the memory alive after this.
	if (mapping_)
		::munmap(mapping_, mappingSize_);
	mapping_ = nullptr;
	mappingSize_ = 0;
	if (memfd_ >= 0)
		::close(memfd_);
	memfd_ = -1;
}

void FakeV4l2Device::setModes(std::vector<Mode> modes)
{
	std::lock_guard lock(mutex_);
	modes_ = std::move(modes);
	resetStreamLocked();
}

void FakeV4l2Device::setCapabilities(uint32_t deviceCaps)
{
	std::lock_guard lock(mutex_);
	deviceCaps_ = deviceCaps;
}

void FakeV4l2Device::setFrames(uint32_t fourcc, std::vector<std::vector<uint8_t>> frames)
{
	std::lock_guard lock(mutex_);
	frames_[fourcc] = std::move(frames);
}

void FakeV4l2Device::setPaced(bool paced)
{
	std::lock_guard lock(mutex_);
	paced_ = paced;
}

void FakeV4l2Device::dropFrames(int count)
{
	std::lock_guard lock(mutex_);
	dropNext_ += count;
}

void FakeV4l2Device::corruptNext(int count)
{
	std::lock_guard lock(mutex_);
	corruptNext_ += count;
}

void FakeV4l2Device::setStalled(bool stalled)
{
	{
		std::lock_guard lock(mutex_);
		stalled_ = stalled;
	}
	wake();
}

void FakeV4l2Device::vanish()
{
	{
		std::lock_guard lock(mutex_);
		vanished_ = true;
		generation_++; // every open handle is now stale
	}
	wake();
}

void FakeV4l2Device::comeBack()
{
	std::lock_guard lock(mutex_);
	vanished_ = false;
	resetStreamLocked();
}

void FakeV4l2Device::setOutputMode()
{
	std::lock_guard lock(mutex_);
	output_ = true;
	deviceCaps_ = V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_READWRITE | V4L2_CAP_STREAMING;
	outPix_ = {};
	outPix_.pixelformat = V4L2_PIX_FMT_YUYV;
	outPix_.width = 640;
	outPix_.height = 480;
	adjustOutputFormatLocked(outPix_);
}

void FakeV4l2Device::grantOutputSize(int width, int height)
{
	std::lock_guard lock(mutex_);
	grantWidth_ = width;
	grantHeight_ = height;
}

void FakeV4l2Device::grantOutputFormat(uint32_t fourcc)
{
	std::lock_guard lock(mutex_);
	grantFormat_ = fourcc;
}

void FakeV4l2Device::setWriteError(int error)
{
	std::lock_guard lock(mutex_);
	writeError_ = error;
}

void FakeV4l2Device::setWriteLimit(size_t bytes)
{
	std::lock_guard lock(mutex_);
	writeLimit_ = bytes;
}

v4l2_pix_format FakeV4l2Device::outputFormat() const
{
	std::lock_guard lock(mutex_);
	return outPix_;
}

v4l2_fract FakeV4l2Device::outputTimePerFrame() const
{
	std::lock_guard lock(mutex_);
	return outInterval_;
}

uint64_t FakeV4l2Device::framesWritten() const
{
	std::lock_guard lock(mutex_);
	return writes_;
}

std::vector<uint8_t> FakeV4l2Device::writtenFrame(int back) const
{
	std::lock_guard lock(mutex_);
	if (back < 0 || back >= kKeptFrames || static_cast<uint64_t>(back) >= writes_)
		return {};
	return written_[(writes_ - 1 - static_cast<uint64_t>(back)) % kKeptFrames];
}

int32_t FakeV4l2Device::control(uint32_t id) const
{
	std::lock_guard lock(mutex_);
	auto it = controls_.find(id);
	return it == controls_.end() ? -1 : it->second;
}

int FakeV4l2Device::queuedBuffers() const
{
	std::lock_guard lock(mutex_);
	return static_cast<int>(queue_.size());
}

int FakeV4l2Device::opens() const
{
	std::lock_guard lock(mutex_);
	return opens_;
}

int FakeV4l2Device::openHandles() const
{
	std::lock_guard lock(mutex_);
	return static_cast<int>(handles_.size());
}

void FakeV4l2Device::wake()
{
	const uint64_t one = 1;
	[[maybe_unused]] ssize_t n = ::write(wakeFd_, &one, sizeof(one));
}

// A freshly plugged-in camera: default format, auto controls on, no buffers.
void FakeV4l2Device::resetStreamLocked()
{
	pix_ = {};
	pix_.pixelformat = modes_.empty() ? V4L2_PIX_FMT_MJPEG : modes_[0].fourcc;
	pix_.width = 640;
	pix_.height = 480;
	adjustFormatLocked(pix_);
	fps_ = 30;
	controls_ = { { V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_APERTURE_PRIORITY },
		      { V4L2_CID_EXPOSURE_ABSOLUTE, 156 },
		      { V4L2_CID_AUTOGAIN, 1 },
		      { V4L2_CID_GAIN, 64 },
		      { V4L2_CID_AUTO_WHITE_BALANCE, 1 },
		      { V4L2_CID_WHITE_BALANCE_TEMPERATURE, 4600 } };
	releaseMemoryLocked();
	ownerFd_ = -1;
	buffers_.clear();
	queue_.clear();
	streaming_ = false;
	sequence_ = 0;
	served_ = 0;
}

int FakeV4l2Device::open(const char *, int)
{
	std::lock_guard lock(mutex_);
	if (vanished_)
		return fail(ENOENT);
	const int fd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
	if (fd < 0)
		return -1;
	handles_[fd] = generation_;
	opens_++;
	return fd;
}

int FakeV4l2Device::close(int fd)
{
	std::lock_guard lock(mutex_);
	auto it = handles_.find(fd);
	if (it == handles_.end())
		return fail(EBADF);
	// Closing the handle that owns the buffers frees them, as the kernel does.
	if (fd == ownerFd_) {
		streaming_ = false;
		queue_.clear();
		buffers_.clear();
		releaseMemoryLocked();
		ownerFd_ = -1;
	}
	handles_.erase(it);
	return ::close(fd);
}

void FakeV4l2Device::adjustFormatLocked(v4l2_pix_format &pix) const
{
	const Mode *mode = nullptr;
	for (const Mode &m : modes_)
		if (m.fourcc == pix.pixelformat)
			mode = &m;
	if (!mode && !modes_.empty())
		mode = &modes_[0]; // drivers substitute a format they have
	if (!mode)
		return;
	pix.pixelformat = mode->fourcc;
	if (mode->step > 0) {
		auto snap = [&](uint32_t v, int lo, int hi) {
			const int c = std::clamp(static_cast<int>(v), lo, hi);
			return static_cast<uint32_t>(lo + (c - lo) / mode->step * mode->step);
		};
		pix.width = snap(pix.width, mode->sizes[0].first, mode->sizes[1].first);
		pix.height = snap(pix.height, mode->sizes[0].second, mode->sizes[1].second);
	} else {
		auto best = *std::min_element(
		        mode->sizes.begin(), mode->sizes.end(), [&](auto a, auto b) {
			        auto d = [&](std::pair<int, int> s) {
				        return std::abs(s.first - static_cast<int>(pix.width)) +
				               std::abs(s.second - static_cast<int>(pix.height));
			        };
			        return d(a) < d(b);
		        });
		pix.width = static_cast<uint32_t>(best.first);
		pix.height = static_cast<uint32_t>(best.second);
	}
	pix.field = V4L2_FIELD_NONE;
	pix.colorspace = V4L2_COLORSPACE_SRGB;
	switch (pix.pixelformat) {
	case V4L2_PIX_FMT_YUYV:
		pix.bytesperline = pix.width * 2;
		pix.sizeimage = pix.bytesperline * pix.height;
		break;
	case V4L2_PIX_FMT_NV12:
		pix.bytesperline = pix.width;
		pix.sizeimage = pix.width * pix.height * 3 / 2;
		break;
	default: // compressed: room for the largest frame
		pix.bytesperline = 0;
		pix.sizeimage = pix.width * pix.height * 2;
		break;
	}
}

// As v4l2loopback: any size it can hold, the format asked for, the line and
// image sizes computed for it; or what the test told it to grant instead.
void FakeV4l2Device::adjustOutputFormatLocked(v4l2_pix_format &pix) const
{
	if (grantFormat_)
		pix.pixelformat = grantFormat_;
	if (grantWidth_ > 0) {
		pix.width = static_cast<uint32_t>(grantWidth_);
		pix.height = static_cast<uint32_t>(grantHeight_);
	}
	pix.width = std::clamp<uint32_t>(pix.width, 2, 8192);
	pix.height = std::clamp<uint32_t>(pix.height, 1, 8192);
	pix.field = V4L2_FIELD_NONE;
	pix.colorspace = V4L2_COLORSPACE_SRGB;
	pix.bytesperline = pix.pixelformat == V4L2_PIX_FMT_NV12 ? pix.width : pix.width * 2;
	pix.sizeimage = pix.pixelformat == V4L2_PIX_FMT_NV12 ? pix.width * pix.height * 3 / 2
	                                                     : pix.bytesperline * pix.height;
}

int FakeV4l2Device::outputIoctlLocked(unsigned long request, void *arg)
{
	switch (request) {
	case VIDIOC_G_FMT:
	case VIDIOC_S_FMT:
	case VIDIOC_TRY_FMT: {
		auto *f = static_cast<v4l2_format *>(arg);
		if (request == VIDIOC_G_FMT) {
			f->fmt.pix = outPix_;
			return 0;
		}
		adjustOutputFormatLocked(f->fmt.pix);
		if (request == VIDIOC_S_FMT)
			outPix_ = f->fmt.pix;
		return 0;
	}
	case VIDIOC_G_PARM:
	case VIDIOC_S_PARM: {
		auto *p = static_cast<v4l2_streamparm *>(arg);
		if (request == VIDIOC_S_PARM && p->parm.output.timeperframe.numerator > 0 &&
		    p->parm.output.timeperframe.denominator > 0)
			outInterval_ = p->parm.output.timeperframe;
		p->parm.output = {};
		p->parm.output.capability = V4L2_CAP_TIMEPERFRAME;
		p->parm.output.timeperframe = outInterval_;
		return 0;
	}
	default:
		return fail(ENOTTY);
	}
}

// EBADF for a handle never opened here, ENODEV for one the device's loss made
// stale, 0 for a live one.
int FakeV4l2Device::handleErrorLocked(int fd) const
{
	auto it = handles_.find(fd);
	if (it == handles_.end())
		return EBADF;
	return vanished_ || it->second != generation_ ? ENODEV : 0;
}

ssize_t FakeV4l2Device::write(int fd, const void *buf, size_t n)
{
	std::lock_guard lock(mutex_);
	if (const int e = handleErrorLocked(fd))
		return fail(e);
	if (!output_)
		return fail(EINVAL);
	if (writeError_)
		return fail(writeError_);
	const size_t taken = std::min(n, writeLimit_);
	if (written_.empty())
		written_.resize(kKeptFrames);
	const auto *bytes = static_cast<const uint8_t *>(buf);
	written_[writes_ % kKeptFrames].assign(bytes, bytes + taken);
	writes_++;
	return static_cast<ssize_t>(taken);
}

int FakeV4l2Device::ioctl(int fd, unsigned long request, void *arg)
{
	std::lock_guard lock(mutex_);
	if (const int e = handleErrorLocked(fd))
		return fail(e);
	callerFd_ = fd;
	return ioctlLocked(request, arg);
}

int FakeV4l2Device::ioctlLocked(unsigned long request, void *arg)
{
	switch (request) {
	case VIDIOC_QUERYCAP: {
		auto *c = static_cast<v4l2_capability *>(arg);
		*c = {};
		std::strncpy(reinterpret_cast<char *>(c->driver), "fake", sizeof(c->driver) - 1);
		std::strncpy(reinterpret_cast<char *>(c->card),
		             output_ ? "Fake loopback" : "Fake camera", sizeof(c->card) - 1);
		std::strncpy(reinterpret_cast<char *>(c->bus_info), "platform:fake",
		             sizeof(c->bus_info) - 1);
		c->version = 0x060100;
		c->device_caps = deviceCaps_;
		c->capabilities = deviceCaps_ | V4L2_CAP_DEVICE_CAPS;
		return 0;
	}
	case VIDIOC_ENUM_FMT: {
		auto *d = static_cast<v4l2_fmtdesc *>(arg);
		if (d->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || d->index >= modes_.size())
			return fail(EINVAL);
		const uint32_t f = modes_[d->index].fourcc;
		const uint32_t index = d->index;
		*d = {};
		d->index = index;
		d->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		d->pixelformat = f;
		d->flags = f == V4L2_PIX_FMT_MJPEG ? V4L2_FMT_FLAG_COMPRESSED : 0;
		const char *name = f == V4L2_PIX_FMT_MJPEG  ? "Motion-JPEG"
		                   : f == V4L2_PIX_FMT_YUYV ? "YUYV 4:2:2"
		                                            : "Y/UV 4:2:0";
		std::strncpy(reinterpret_cast<char *>(d->description), name,
		             sizeof(d->description) - 1);
		return 0;
	}
	case VIDIOC_ENUM_FRAMESIZES: {
		auto *e = static_cast<v4l2_frmsizeenum *>(arg);
		for (const Mode &m : modes_) {
			if (m.fourcc == e->pixel_format && m.step > 0 && e->index == 0) {
				e->type = V4L2_FRMSIZE_TYPE_STEPWISE;
				e->stepwise = { static_cast<uint32_t>(m.sizes[0].first),
					        static_cast<uint32_t>(m.sizes[1].first),
					        static_cast<uint32_t>(m.step),
					        static_cast<uint32_t>(m.sizes[0].second),
					        static_cast<uint32_t>(m.sizes[1].second),
					        static_cast<uint32_t>(m.step) };
				return 0;
			}
			if (m.fourcc == e->pixel_format && m.step == 0 &&
			    e->index < m.sizes.size()) {
				e->type = V4L2_FRMSIZE_TYPE_DISCRETE;
				e->discrete.width = static_cast<uint32_t>(m.sizes[e->index].first);
				e->discrete.height =
				        static_cast<uint32_t>(m.sizes[e->index].second);
				return 0;
			}
		}
		return fail(EINVAL);
	}
	case VIDIOC_ENUM_FRAMEINTERVALS: {
		auto *e = static_cast<v4l2_frmivalenum *>(arg);
		for (const Mode &m : modes_) {
			if (m.fourcc != e->pixel_format)
				continue;
			const bool sized = m.step > 0 ||
			                   std::any_of(m.sizes.begin(), m.sizes.end(), [&](auto s) {
				                   return s.first == static_cast<int>(e->width) &&
				                          s.second == static_cast<int>(e->height);
			                   });
			if (!sized || e->index >= m.fps.size())
				return fail(EINVAL);
			e->type = V4L2_FRMIVAL_TYPE_DISCRETE;
			e->discrete.numerator = 1000;
			e->discrete.denominator =
			        static_cast<uint32_t>(std::lround(m.fps[e->index] * 1000));
			return 0;
		}
		return fail(EINVAL);
	}
	case VIDIOC_G_FMT:
	case VIDIOC_S_FMT:
	case VIDIOC_TRY_FMT: {
		auto *f = static_cast<v4l2_format *>(arg);
		if (output_ && f->type == V4L2_BUF_TYPE_VIDEO_OUTPUT)
			return outputIoctlLocked(request, arg);
		if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
			return fail(EINVAL);
		if (request == VIDIOC_G_FMT) {
			f->fmt.pix = pix_;
			return 0;
		}
		adjustFormatLocked(f->fmt.pix);
		if (request == VIDIOC_S_FMT) {
			if (!buffers_.empty())
				return fail(EBUSY);
			pix_ = f->fmt.pix;
		}
		return 0;
	}
	case VIDIOC_G_PARM:
	case VIDIOC_S_PARM: {
		auto *p = static_cast<v4l2_streamparm *>(arg);
		if (output_ && p->type == V4L2_BUF_TYPE_VIDEO_OUTPUT)
			return outputIoctlLocked(request, arg);
		if (p->type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
			return fail(EINVAL);
		if (request == VIDIOC_S_PARM && p->parm.capture.timeperframe.numerator > 0) {
			const double want = double(p->parm.capture.timeperframe.denominator) /
			                    p->parm.capture.timeperframe.numerator;
			for (const Mode &m : modes_)
				if (m.fourcc == pix_.pixelformat && !m.fps.empty())
					fps_ = *std::min_element(m.fps.begin(), m.fps.end(),
					                         [&](double a, double b) {
						                         return std::abs(a - want) <
						                                std::abs(b - want);
					                         });
		}
		p->parm.capture = {};
		p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
		p->parm.capture.timeperframe.numerator = 1000;
		p->parm.capture.timeperframe.denominator =
		        static_cast<uint32_t>(std::lround(fps_ * 1000));
		return 0;
	}
	case VIDIOC_REQBUFS: {
		auto *r = static_cast<v4l2_requestbuffers *>(arg);
		if (r->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || r->memory != V4L2_MEMORY_MMAP)
			return fail(EINVAL);
		if (streaming_)
			return fail(EBUSY);
		releaseMemoryLocked();
		buffers_.clear();
		queue_.clear();
		r->count = std::min<uint32_t>(r->count, 8);
		if (r->count == 0)
			return 0;
		const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
		bufferSize_ = (pix_.sizeimage + page - 1) / page * page;
		memfd_ = memfd_create("fake-v4l2", MFD_CLOEXEC);
		if (memfd_ < 0 ||
		    ftruncate(memfd_, static_cast<off_t>(bufferSize_ * r->count)) != 0)
			return fail(ENOMEM);
		// The device's own view of its buffers, where it writes each frame.
		void *p = ::mmap(nullptr, bufferSize_ * r->count, PROT_READ | PROT_WRITE,
		                 MAP_SHARED, memfd_, 0);
		if (p == MAP_FAILED)
			return fail(ENOMEM);
		mapping_ = static_cast<uint8_t *>(p);
		mappingSize_ = bufferSize_ * r->count;
		ownerFd_ = callerFd_;
		buffers_.resize(r->count);
		for (uint32_t i = 0; i < r->count; i++)
			buffers_[i].offset = bufferSize_ * i;
		return 0;
	}
	case VIDIOC_QUERYBUF:
	case VIDIOC_QBUF: {
		auto *b = static_cast<v4l2_buffer *>(arg);
		if (b->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b->memory != V4L2_MEMORY_MMAP ||
		    b->index >= buffers_.size())
			return fail(EINVAL);
		Buffer &buf = buffers_[b->index];
		if (request == VIDIOC_QBUF) {
			if (buf.queued)
				return fail(EINVAL);
			buf.queued = true;
			queue_.push_back(b->index);
			wake(); // a consumer's release can end a wait for a free buffer
		}
		b->m.offset = static_cast<uint32_t>(buf.offset);
		b->length = static_cast<uint32_t>(bufferSize_);
		b->flags = buf.queued ? V4L2_BUF_FLAG_QUEUED : 0;
		return 0;
	}
	case VIDIOC_DQBUF: {
		auto *b = static_cast<v4l2_buffer *>(arg);
		if (b->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b->memory != V4L2_MEMORY_MMAP ||
		    !streaming_)
			return fail(EINVAL);
		int64_t wait = 0;
		if (!frameReadyLocked(nowNs(), wait))
			return fail(EAGAIN);
		const uint32_t index = queue_.front();
		queue_.pop_front();
		buffers_[index].queued = false;
		fillLocked(index, *b);
		return 0;
	}
	case VIDIOC_STREAMON:
	case VIDIOC_STREAMOFF: {
		if (*static_cast<int *>(arg) != V4L2_BUF_TYPE_VIDEO_CAPTURE)
			return fail(EINVAL);
		if (request == VIDIOC_STREAMON) {
			if (buffers_.empty())
				return fail(EINVAL);
			if (!streaming_)
				streamStartNs_ = nowNs();
			streaming_ = true;
		} else {
			streaming_ = false;
			queue_.clear();
			for (Buffer &buf : buffers_)
				buf.queued = false;
		}
		return 0;
	}
	case VIDIOC_G_CTRL:
	case VIDIOC_S_CTRL: {
		auto *c = static_cast<v4l2_control *>(arg);
		auto it = controls_.find(c->id);
		if (it == controls_.end())
			return fail(EINVAL);
		if (request == VIDIOC_G_CTRL)
			c->value = it->second;
		else
			it->second = c->value;
		return 0;
	}
	default:
		return fail(ENOTTY);
	}
}

bool FakeV4l2Device::frameReadyLocked(int64_t now, int64_t &waitNs) const
{
	waitNs = -1;
	if (!streaming_ || stalled_ || queue_.empty())
		return false;
	if (!paced_)
		return true;
	// A frame is ready a frame period after its timestamp (the start of its
	// exposure), and a dropped frame's time passes too: frames never arrive
	// before their own timestamps, as with a real camera.
	const uint64_t next = uint64_t{ sequence_ } + static_cast<uint64_t>(dropNext_);
	const int64_t due =
	        streamStartNs_ + static_cast<int64_t>(std::llround((next + 1) * 1e9 / fps_));
	waitNs = due - now;
	return waitNs <= 0;
}

const std::vector<uint8_t> &FakeV4l2Device::frameBytesLocked()
{
	auto given = frames_.find(pix_.pixelformat);
	if (given != frames_.end() && !given->second.empty())
		return given->second[served_ % given->second.size()];
	// Four generated frames per format and size, made once.
	constexpr uint64_t kPatterns = 4;
	const uint64_t key =
	        (uint64_t{ pix_.pixelformat } << 32) | (uint64_t{ pix_.width } << 16) | pix_.height;
	auto &frames = patterns_[key];
	if (frames.empty())
		for (uint64_t i = 0; i < kPatterns; i++) {
			const cv::Mat img = patternImage(static_cast<int>(pix_.width),
			                                 static_cast<int>(pix_.height), i);
			frames.push_back(pix_.pixelformat == V4L2_PIX_FMT_YUYV   ? toYuyv(img)
			                 : pix_.pixelformat == V4L2_PIX_FMT_NV12 ? toNv12(img)
			                                                         : toJpeg(img));
		}
	return frames[served_ % kPatterns];
}

void FakeV4l2Device::fillLocked(uint32_t index, v4l2_buffer &b)
{
	const std::vector<uint8_t> &bytes = frameBytesLocked();
	const size_t n = std::min(bytes.size(), bufferSize_);
	if (mapping_)
		std::memcpy(mapping_ + buffers_[index].offset, bytes.data(), n);
	sequence_ += static_cast<uint32_t>(dropNext_);
	dropNext_ = 0;
	const int64_t t =
	        streamStartNs_ + static_cast<int64_t>(std::llround(sequence_ * 1e9 / fps_));
	b = {};
	b.index = index;
	b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	b.memory = V4L2_MEMORY_MMAP;
	b.bytesused = static_cast<uint32_t>(n);
	b.length = static_cast<uint32_t>(bufferSize_);
	b.m.offset = static_cast<uint32_t>(buffers_[index].offset);
	b.field = V4L2_FIELD_NONE;
	b.sequence = sequence_++;
	b.timestamp.tv_sec = t / 1000000000;
	b.timestamp.tv_usec = (t % 1000000000) / 1000;
	b.flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
	if (corruptNext_ > 0) {
		corruptNext_--;
		b.flags |= V4L2_BUF_FLAG_ERROR;
	}
	served_++;
	// The camera's automatic exposure drifts while it is on, so a lock shows.
	if (controls_[V4L2_CID_EXPOSURE_AUTO] != V4L2_EXPOSURE_MANUAL)
		controls_[V4L2_CID_EXPOSURE_ABSOLUTE]++;
	if (controls_[V4L2_CID_AUTOGAIN] != 0)
		controls_[V4L2_CID_GAIN] = 64 + static_cast<int32_t>(served_ % 8);
}

void *FakeV4l2Device::mmap(void *addr, size_t length, int prot, int flags, int fd, off_t offset)
{
	std::lock_guard lock(mutex_);
	auto it = handles_.find(fd);
	if (it == handles_.end() || vanished_ || it->second != generation_) {
		errno = it == handles_.end() ? EBADF : ENODEV;
		return MAP_FAILED;
	}
	const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
	if (memfd_ < 0 || static_cast<size_t>(offset) % page != 0 || length > bufferSize_ ||
	    static_cast<size_t>(offset) + length > bufferSize_ * buffers_.size()) {
		errno = EINVAL;
		return MAP_FAILED;
	}
	return ::mmap(addr, length, prot, flags, memfd_, offset);
}

int FakeV4l2Device::munmap(void *addr, size_t length)
{
	return ::munmap(addr, length);
}

int FakeV4l2Device::poll(struct pollfd *fds, unsigned long nfds, int timeoutMs)
{
	// Our handles are answered from the device's state; other descriptors (an
	// interrupt eventfd) by the kernel, with our own wake-up among them so that
	// a fault injected from another thread ends the wait.
	constexpr size_t kMax = 8;
	if (nfds + 1 > kMax)
		return fail(EINVAL);
	const int64_t deadline =
	        timeoutMs < 0 ? INT64_MAX : nowNs() + int64_t{ timeoutMs } * 1000000;
	for (;;) {
		int ready = 0;
		int64_t waitNs = -1;
		pollfd real[kMax];
		bool ours[kMax] = {};
		unsigned long n = 0;
		{
			std::lock_guard lock(mutex_);
			for (unsigned long i = 0; i < nfds; i++) {
				fds[i].revents = 0;
				auto it = handles_.find(fds[i].fd);
				if (it == handles_.end()) {
					real[n++] = { fds[i].fd, fds[i].events, 0 };
					continue;
				}
				ours[i] = true;
				if (vanished_ || it->second != generation_)
					fds[i].revents = POLLERR;
				else if (int64_t w = 0; frameReadyLocked(nowNs(), w))
					fds[i].revents = static_cast<short>(fds[i].events & POLLIN);
				else if (w > 0)
					waitNs = waitNs < 0 ? w : std::min(waitNs, w);
				if (fds[i].revents)
					ready++;
			}
		}
		real[n++] = { wakeFd_, POLLIN, 0 };
		const int64_t left =
		        deadline == INT64_MAX ? -1 : std::max<int64_t>(deadline - nowNs(), 0);
		int64_t sliceNs = ready ? 0 : left;
		if (!ready && waitNs >= 0)
			sliceNs = sliceNs < 0 ? waitNs : std::min(sliceNs, waitNs);
		const int sliceMs =
		        sliceNs < 0 ? -1 : static_cast<int>((sliceNs + 999999) / 1000000);
		const int r = ::poll(real, n, sliceMs);
		if (r < 0)
			return -1;
		if (real[n - 1].revents & POLLIN) {
			uint64_t count = 0;
			[[maybe_unused]] ssize_t got = ::read(wakeFd_, &count, sizeof(count));
		}
		// Our requests for the other descriptors were made in order.
		for (unsigned long i = 0, j = 0; i < nfds && j + 1 < n; i++)
			if (!ours[i] && real[j].fd == fds[i].fd)
				fds[i].revents = real[j++].revents;
		ready = 0;
		for (unsigned long i = 0; i < nfds; i++)
			ready += fds[i].revents ? 1 : 0;
		if (ready)
			return ready;
		if (deadline != INT64_MAX && nowNs() >= deadline)
			return 0;
	}
}

} // namespace th::test
