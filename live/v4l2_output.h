#pragma once

// The virtual webcam sink: frames written to a V4L2 output device (a
// v4l2loopback node), which video-call programs, browsers and OBS then open as
// a camera. The device is negotiated once for YUYV at a fixed size and rate;
// each BGR frame is converted into a buffer allocated at open and handed to the
// driver with write(2), so a frame allocates nothing.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "capture/v4l2_device.h"
#include "platform/error.h"

namespace th {

class V4l2Output
{
public:
	// Opens `path` (non-blocking), checks it is a video output device that takes
	// write(), and sets YUYV at width x height (width even) and `fps`. A path
	// that does not exist is NotFound; a node that is not an output device, or
	// a driver that grants another size or format, is Unsupported.
	static Result<std::unique_ptr<V4l2Output>> open(V4l2Device &device, const std::string &path,
	                                                int width, int height, double fps);
	// The same on the kernel's devices.
	static Result<std::unique_ptr<V4l2Output>> open(const std::string &path, int width,
	                                                int height, double fps);

	~V4l2Output();
	V4l2Output(const V4l2Output &) = delete;
	V4l2Output &operator=(const V4l2Output &) = delete;

	// Converts a CV_8UC3 BGR frame of the negotiated size to YUYV (BT.601,
	// limited range) and writes it. A device that cannot take a frame now
	// (EAGAIN: no reader, or its buffers are full) skips it and counts it; that
	// is not an error. InvalidArgument for a frame of another size or type,
	// DeviceLost when the device is gone (ENODEV), Io for any other failure or a
	// short write.
	Status write(const cv::Mat &bgr);

	const std::string &path() const { return path_; }
	int width() const { return width_; }
	int height() const { return height_; }
	// The rate the driver reports after S_PARM, or the one asked for when the
	// driver does not set one.
	double fps() const { return fps_; }
	uint64_t written() const { return written_; }
	uint64_t skipped() const { return skipped_; }

private:
	V4l2Output(V4l2Device &device, std::string path, int fd);
	Status negotiate(int width, int height, double fps);

	V4l2Device &device_;
	std::string path_;
	int fd_ = -1;
	int width_ = 0;
	int height_ = 0;
	double fps_ = 0;
	size_t bytesPerLine_ = 0;
	std::vector<uint8_t> frame_; // one YUYV frame, sized at open
	uint64_t written_ = 0;
	uint64_t skipped_ = 0;
};

// Converts BGR to packed YUYV 4:2:2 (BT.601 limited range), each row of `out`
// `bytesPerLine` bytes apart. `bgr` is CV_8UC3 with an even number of columns.
void bgrToYuyv(const cv::Mat &bgr, uint8_t *out, size_t bytesPerLine);

} // namespace th
