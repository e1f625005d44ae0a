#pragma once

// Where frames come from: a camera (V4L2, libcamera: a later issue), a video
// file or image folder, or a recorded take. Every source delivers BGR images;
// sources whose device or file holds compressed frames also hand over the bytes
// as delivered, so that a recorder can store them without re-encoding.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "platform/error.h"

namespace th {

struct FrameFormat {
	int width = 0;
	int height = 0;
	double fps = 0;          // nominal rate (the container's, or the device's)
	std::string pixelFormat; // "BGR3", "MJPG": the form in which the source gets its frames
};

struct Frame {
	cv::Mat image; // CV_8UC3 BGR, reused between reads when the size is unchanged
	std::vector<uint8_t> encoded; // the bytes as the device delivered them (MJPEG), else empty
	int64_t timestampNs = 0; // capture clock (CLOCK_MONOTONIC ns), or the take's recorded times
	int64_t index = 0;       // 0-based sequence number from the source
};

class FrameSource
{
public:
	virtual ~FrameSource();

	virtual const FrameFormat &format() const = 0;

	// Blocks until the next frame: true with a frame, false at the end of the
	// stream, an Error on a fault (the source names itself in the message).
	// Implementations reuse frame.image and frame.encoded storage.
	virtual Result<bool> read(Frame &frame) = 0;

	// Number of frames when known in advance; -1 for live sources.
	virtual int64_t frameCount() const { return -1; }

	// The URI the source was opened with ("file:...", "take:...", "v4l2:...").
	virtual const std::string &uri() const = 0;
};

} // namespace th
