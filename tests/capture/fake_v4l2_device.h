#pragma once

// An in-process V4L2 camera for tests, on the kernel's own videodev2.h
// structures: QUERYCAP, ENUM_FMT, ENUM_FRAMESIZES, ENUM_FRAMEINTERVALS,
// G/S/TRY_FMT, G/S_PARM, REQBUFS, QUERYBUF, QBUF, DQBUF (EAGAIN when empty),
// STREAMON/OFF and G/S_CTRL for exposure, gain and white balance. Buffers are
// page-aligned slices of a memfd, so mmap is the real one; each open handle is
// an eventfd, so poll is the real one too.
//
// It serves frames handed to it (JPEG bytes for MJPG, raw bytes for YUYV and
// NV12) or a generated pattern, and on request drops frames (a sequence gap),
// stalls, flags a buffer V4L2_BUF_FLAG_ERROR, vanishes (ENODEV from ioctl,
// POLLERR from poll, ENOENT from open) and comes back. Thread-safe.
//
// In output mode it is instead a v4l2loopback device waiting for its writer:
// QUERYCAP reports V4L2_CAP_VIDEO_OUTPUT and V4L2_CAP_READWRITE, G/S/TRY_FMT and
// G/S_PARM take the OUTPUT type, and write() records each frame. On request it
// grants another size or format than asked, fails writes with an errno (EAGAIN,
// ENODEV, ...) or writes only part of a frame.

#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <vector>

#include <linux/videodev2.h>

#include "capture/v4l2_device.h"

namespace th::test {

class FakeV4l2Device : public V4l2Device
{
public:
	struct Mode {
		uint32_t fourcc;
		std::vector<std::pair<int, int>> sizes;
		std::vector<double> fps;
		// A stepwise range instead of discrete sizes: sizes[0] to sizes[1] in steps of
		// `step`.
		int step = 0;
	};

	// MJPG, YUYV and NV12 at 320x240, 640x480 and 1280x720; 15, 30 and 60 fps.
	FakeV4l2Device();
	~FakeV4l2Device() override;

	// Configuration (before streaming).
	void setModes(std::vector<Mode> modes);
	void setCapabilities(uint32_t deviceCaps);
	// Frames served in turn (cycled) for `fourcc` instead of the pattern.
	void setFrames(uint32_t fourcc, std::vector<std::vector<uint8_t>> frames);
	// Frames become ready at the negotiated rate in real time; otherwise at once.
	void setPaced(bool paced);

	// Faults.
	void dropFrames(int count); // the next frame's sequence jumps by `count`
	void corruptNext(int count = 1);
	void setStalled(bool stalled);
	void vanish();
	void comeBack();

	// Output mode (before the writer opens it).
	void setOutputMode();
	void grantOutputSize(int width, int height);
	void grantOutputFormat(uint32_t fourcc);
	// Every write fails with `error` until it is set back to 0.
	void setWriteError(int error);
	// A write takes at most `bytes` (v4l2loopback truncates to its buffer size).
	void setWriteLimit(size_t bytes);

	// Inspection.
	int32_t control(uint32_t id) const;
	int queuedBuffers() const;
	int opens() const;
	int openHandles() const;
	v4l2_pix_format outputFormat() const;
	v4l2_fract outputTimePerFrame() const;
	uint64_t framesWritten() const;
	// One of the last kKeptFrames frames written, `back` frames before the newest.
	std::vector<uint8_t> writtenFrame(int back = 0) const;
	static constexpr int kKeptFrames = 4;

	// V4l2Device
	int open(const char *path, int flags) override;
	int close(int fd) override;
	int ioctl(int fd, unsigned long request, void *arg) override;
	void *mmap(void *addr, size_t length, int prot, int flags, int fd, off_t offset) override;
	int munmap(void *addr, size_t length) override;
	int poll(struct pollfd *fds, unsigned long nfds, int timeoutMs) override;
	ssize_t write(int fd, const void *buf, size_t n) override;

private:
	struct Buffer {
		size_t offset = 0;
		bool queued = false;
	};

	int handleErrorLocked(int fd) const;
	int ioctlLocked(unsigned long request, void *arg);
	int outputIoctlLocked(unsigned long request, void *arg);
	void adjustOutputFormatLocked(v4l2_pix_format &pix) const;
	bool frameReadyLocked(int64_t nowNs, int64_t &waitNs) const;
	void fillLocked(uint32_t index, v4l2_buffer &b);
	void adjustFormatLocked(v4l2_pix_format &pix) const;
	const std::vector<uint8_t> &frameBytesLocked();
	void resetStreamLocked();
	void releaseMemoryLocked();
	void wake();

	mutable std::mutex mutex_;
	std::vector<Mode> modes_;
	uint32_t deviceCaps_ = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
	std::map<uint32_t, std::vector<std::vector<uint8_t>>> frames_;
	std::map<uint64_t, std::vector<std::vector<uint8_t>>> patterns_; // by fourcc and size
	bool paced_ = false;

	std::map<int, int> handles_; // fd -> generation
	int generation_ = 0;
	bool vanished_ = false;
	int opens_ = 0;
	int wakeFd_ = -1;

	v4l2_pix_format pix_{};
	double fps_ = 30;
	std::map<uint32_t, int32_t> controls_;
	int memfd_ = -1;
	int ownerFd_ = -1;  // the handle that allocated the buffers
	int callerFd_ = -1; // the handle of the ioctl in progress
	uint8_t *mapping_ = nullptr;
	size_t mappingSize_ = 0;
	size_t bufferSize_ = 0;
	std::vector<Buffer> buffers_;
	std::deque<uint32_t> queue_;
	bool streaming_ = false;
	int64_t streamStartNs_ = 0;
	uint32_t sequence_ = 0;
	uint64_t served_ = 0;
	int dropNext_ = 0;
	int corruptNext_ = 0;
	bool stalled_ = false;

	bool output_ = false;
	v4l2_pix_format outPix_{};
	v4l2_fract outInterval_{ 1, 30 };
	int grantWidth_ = 0, grantHeight_ = 0;
	uint32_t grantFormat_ = 0;
	int writeError_ = 0;
	size_t writeLimit_ = SIZE_MAX;
	// A ring of the last frames, each slot reused so that recording a frame of
	// a size seen before allocates nothing.
	std::vector<std::vector<uint8_t>> written_;
	uint64_t writes_ = 0;
};

} // namespace th::test

#include <opencv2/core.hpp>

namespace th::test {

// Raw frames in the device formats, with BT.601 limited-range YCbCr (what
// cameras deliver and what OpenCV's YUV conversions expect).
std::vector<uint8_t> toYuyv(const cv::Mat &bgr);
std::vector<uint8_t> toNv12(const cv::Mat &bgr);
std::vector<uint8_t> toJpeg(const cv::Mat &bgr, int quality = 90);

} // namespace th::test
