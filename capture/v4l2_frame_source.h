#pragma once

// Video capture from a V4L2 device (v4l2:/dev/videoN?width=&height=&fps=&format=
// &buffers=&lock_exposure=&timeout_ms=): capability check, negotiation of the
// nearest size and rate (what was granted is logged), mmap streaming with a
// small pool of buffers, the buffers' monotonic timestamps and sequence numbers.
//
// grab() hands out a device buffer without a copy; it goes back to the driver
// when its last holder releases it, on any thread, even after the source has
// closed. read() is grab() plus decoding on the caller's thread, for callers of
// the plain FrameSource interface.
//
// Faults: a timeout or an interrupt() is ErrorCode::Timeout, a buffer the
// driver flagged as bad is Transient (counted, and given back), a vanished
// device is DeviceLost. After DeviceLost the source stays lost until the caller
// calls reopen(), which retries with a back-off up to its deadline and marks
// the next frame as a discontinuity: the caller decides whether to wait.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "capture/frame_decoder.h"
#include "capture/frame_source.h"
#include "capture/v4l2_device.h"
#include "platform/error.h"

namespace th {

struct SourceUri;

struct V4l2Options {
	int width = 640;
	int height = 480;
	double fps = 30;
	std::string pixelFormat = "MJPG"; // "MJPG", "YUYV" or "NV12"
	int buffers = 4;                  // at least four
	// Lock exposure, gain and white balance at the values the camera's
	// automatic control reached this many seconds after the first frame; < 0: never.
	double lockExposureSeconds = -1;
	int timeoutMs = 2000; // a grab that sees no frame this long is a Timeout
};

// The query parameters of a v4l2: URI, validated.
Result<V4l2Options> v4l2OptionsFromUri(const SourceUri &uri);

struct V4l2Stats {
	int64_t frames = 0;         // frames delivered
	int64_t droppedFrames = 0;  // gaps in the device's sequence numbers
	int64_t corruptBuffers = 0; // buffers the driver flagged V4L2_BUF_FLAG_ERROR
	int64_t timeouts = 0;       // grabs that ended without a frame (deadline or interrupt)
	int64_t deviceLosses = 0;
	int64_t reopens = 0; // successful reopen() calls
	bool exposureLocked = false;
};

class V4l2FrameSource : public FrameSource
{
public:
	// `device` must outlive the source and every frame it hands out.
	static Result<std::unique_ptr<V4l2FrameSource>> open(V4l2Device &device,
	                                                     const std::string &path,
	                                                     const V4l2Options &options,
	                                                     const std::string &uri);
	// For the scheme table: the kernel's device.
	static Result<std::unique_ptr<FrameSource>> openUri(const SourceUri &uri);

	~V4l2FrameSource() override;

	const FrameFormat &format() const override { return format_; }
	Result<bool> read(Frame &frame) override;
	const std::string &uri() const override { return uri_; }

	// The next frame as delivered. timeoutMs < 0: the options' timeout.
	bool grabs() const override { return true; }
	Result<CapturedFrame> grab(int timeoutMs = -1) override;
	// Ends a blocked (or the next) grab with a Timeout; safe from any thread.
	void interrupt() override;
	// After DeviceLost: reopens and reconfigures the device, retrying with a
	// back-off (10 ms doubling to 500 ms) until `timeoutMs` has passed. Does
	// nothing while the device is not lost.
	Status reopen(int timeoutMs) override;

	V4l2Stats stats() const;
	int bufferCount() const;

	struct Stream;

private:
	V4l2FrameSource(V4l2Device &device, std::string path, V4l2Options options, std::string uri,
	                int wakeFd);
	Status start();
	Status lockExposure();
	Status restoreLockedControls();
	Error lost(const std::string &what);

	V4l2Device &device_;
	std::string path_;
	V4l2Options options_;
	std::string uri_;
	FrameFormat format_;
	int bytesPerLine_ = 0;
	int wakeFd_; // eventfd: interrupt()
	std::shared_ptr<Stream> stream_;
	bool lost_ = false;
	bool discontinuity_ = false;
	int64_t lastSequence_ = -1;
	int64_t firstTimestampNs_ = -1;
	int64_t delivered_ = 0;
	std::vector<std::pair<uint32_t, int32_t>> lockedControls_; // id, value
	FrameDecoder decoder_;

	struct AtomicStats {
		std::atomic<int64_t> frames{ 0 }, droppedFrames{ 0 }, corruptBuffers{ 0 },
		        timeouts{ 0 }, deviceLosses{ 0 }, reopens{ 0 };
		std::atomic<bool> exposureLocked{ false };
	} stats_;
};

// What `talkinghead devices` shows: each capture device with its formats,
// frame sizes and rates.
struct V4l2SizeInfo {
	int width = 0;
	int height = 0;
	std::vector<double> fps; // discrete rates; for a range, its ends
};
struct V4l2FormatInfo {
	std::string fourcc;
	std::string description;
	std::vector<V4l2SizeInfo> sizes;
};
struct V4l2DeviceInfo {
	std::string path;
	std::string card;
	std::string driver;
	std::string busInfo;
	std::vector<V4l2FormatInfo> formats;
};
struct V4l2DeviceList {
	std::vector<V4l2DeviceInfo> devices;
	std::string reason; // why the list is empty, or which devices were skipped
};

// Queries each of `paths`; nodes that are not capture devices are skipped and named in reason.
V4l2DeviceList listV4l2Devices(V4l2Device &device, const std::vector<std::string> &paths);
// Scans /dev/video*.
V4l2DeviceList listV4l2Devices();

} // namespace th
