#pragma once

// Frames from a camera through libcamera: libcamera:<id or index>?width=&height=&fps=&format=
// The VideoRecording role, the nearest of MJPEG, YUYV and NV12 (or the format
// asked for), buffers from libcamera's allocator mapped once, and a request
// loop whose completions libcamera's thread hands to the reader. Timestamps
// are the sensor's (CLOCK_MONOTONIC, as the V4L2 buffers libcamera gets them
// from). libcamera headers stay out of this one.

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "capture/frame_source.h"

namespace th {

struct SourceUri;

struct LibcameraConfig {
	std::string camera; // a camera id, or its index in libcamera's list
	int width = 640;
	int height = 480;
	double fps = 30;
	std::string format; // "MJPG", "YUYV", "NV12"; empty: the nearest the camera has
};

Result<LibcameraConfig> libcameraConfigFromUri(const SourceUri &uri);

class LibcameraFrameSource : public FrameSource
{
public:
	// `uri` names the source in messages; empty: "libcamera:<camera>".
	static Result<std::unique_ptr<LibcameraFrameSource>> open(const LibcameraConfig &config,
	                                                          const std::string &uri = {});
	~LibcameraFrameSource() override;

	const FrameFormat &format() const override;
	Result<bool> read(Frame &frame) override;
	const std::string &uri() const override;
	// grab(): the frame as the camera delivered it (MJPEG bytes, or YUYV or
	// NV12 planes), copied once into a pool of ours so that the request goes
	// straight back to the camera; decoding is the consumer's.
	bool grabs() const override { return true; }
	Result<CapturedFrame> grab(int timeoutMs = -1) override;

	// Ends a read blocked in another thread (or the next one) with
	// ErrorCode::Timeout. Thread-safe.
	void interrupt() override;

	struct Impl;

private:
	explicit LibcameraFrameSource(std::unique_ptr<Impl> impl);
	std::unique_ptr<Impl> impl_;
};

struct LibcameraCameraInfo {
	std::string id;    // what goes after "libcamera:" (or its index)
	std::string model; // the camera's model property, when it has one
};

struct LibcameraCameraList {
	std::vector<LibcameraCameraInfo> cameras;
	std::string reason; // when there are none: why, in a sentence
};

LibcameraCameraList listLibcameraCameras();

// The pieces of the backend that need no camera, for its tests.

// Our name of a libcamera pixel format (by its DRM fourcc), "" if we take none.
std::string libcameraFormatName(uint32_t fourcc);
// The DRM fourcc of one of our names, 0 if we take none.
uint32_t libcameraFourcc(const std::string &name);

struct LibcameraOffer {
	std::string format;                     // our name
	std::vector<std::pair<int, int>> sizes; // empty: any (a range libcamera adjusts)
};

struct LibcameraChoice {
	std::string format;
	int width = 0;
	int height = 0;
};

// The format asked for (or else the first of MJPG, YUYV, NV12 offered) at the
// offered size nearest the one asked for; an Error naming `uri` and what the
// camera offers when nothing fits.
Result<LibcameraChoice> chooseLibcameraFormat(const std::vector<LibcameraOffer> &offers,
                                              const LibcameraConfig &want, const std::string &uri);

// One YUYV (packed, `uv` unused) or NV12 frame into BGR, with the strides the
// camera gave; `bgr` is reused when its size is unchanged.
Status convertLibcameraFrame(const std::string &format, int width, int height, const uint8_t *y,
                             size_t yStride, const uint8_t *uv, size_t uvStride, cv::Mat &bgr);

} // namespace th
