#pragma once

// Decodes JPEG / Motion-JPEG frames to BGR with libavcodec and libswscale.
//
// Why not cv::imdecode: with a destination Mat (the only way to reuse the
// image buffer) OpenCV 4.6 leaves the destination untouched on most decoding
// failures and returns it as if decoded, so a corrupt frame would pass as a
// copy of the previous one. libavcodec reports every failure, decodes the
// camera MJPEG that omits its Huffman tables, and writes into our buffer.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "platform/error.h"

struct AVCodecContext;
struct AVFrame;
struct AVPacket;
struct SwsContext;

namespace th {

class MjpegDecoder
{
public:
	static Result<std::unique_ptr<MjpegDecoder>> create();
	~MjpegDecoder();
	MjpegDecoder(const MjpegDecoder &) = delete;
	MjpegDecoder &operator=(const MjpegDecoder &) = delete;

	// One frame into `bgr` (CV_8UC3, reused when its size is unchanged). A
	// frame that does not decode cleanly is an Error (Corrupt); `bgr` is then
	// unspecified.
	Status decode(std::span<const uint8_t> jpeg, cv::Mat &bgr);

private:
	MjpegDecoder(AVCodecContext *codec, AVFrame *frame, AVPacket *packet);

	AVCodecContext *codec_;
	AVFrame *frame_;
	AVPacket *packet_;
	SwsContext *sws_ = nullptr;
	std::vector<uint8_t> padded_; // libavcodec reads a little past the end of its input
};

} // namespace th
