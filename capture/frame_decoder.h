#pragma once

// Turns a grabbed frame (capture/frame_source.h CapturedFrame) into a BGR
// image, on the consumer's thread: MJPEG with libjpeg-turbo's TurboJPEG API,
// YUYV and NV12 with OpenCV's colour conversions. One decoder per thread.

#include <cstdint>
#include <span>
#include <string>

#include <opencv2/core.hpp>

#include "capture/frame_source.h"
#include "platform/error.h"

namespace th {

class FrameDecoder
{
public:
	FrameDecoder();
	~FrameDecoder();
	FrameDecoder(const FrameDecoder &) = delete;
	FrameDecoder &operator=(const FrameDecoder &) = delete;

	// Decodes into `bgr` (CV_8UC3, reused when its size is unchanged). A frame
	// whose bytes do not decode, or do not fill the announced size, is an Error
	// (Corrupt); an unknown pixel format is Unsupported.
	Status decode(const CapturedFrame &frame, cv::Mat &bgr);

	Status decodeJpeg(std::span<const uint8_t> jpeg, cv::Mat &bgr);
	Status decodeYuyv(std::span<const uint8_t> data, int width, int height, int bytesPerLine,
	                  cv::Mat &bgr);
	Status decodeNv12(std::span<const uint8_t> data, int width, int height, int bytesPerLine,
	                  cv::Mat &bgr);

private:
	void *tj_ = nullptr; // tjhandle
};

} // namespace th
