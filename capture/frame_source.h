#pragma once

// Where frames come from: a camera (V4L2, libcamera), a video file or image
// folder, or a recorded take. Every source delivers BGR images through read();
// sources whose device or file holds compressed frames also hand over the bytes
// as delivered, so that a recorder can store them without re-encoding.
//
// Live sources also offer grab(): the frame as the device delivered it, in a
// device buffer that can pass to another thread without a copy and goes back to
// the driver when its last holder lets go. Decoding (capture/frame_decoder.h)
// then happens on the consumer's thread.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "platform/error.h"

namespace th {

struct FrameFormat {
	int width = 0;
	int height = 0;
	double fps = 0;          // nominal rate (the container's, or the device's)
	std::string pixelFormat; // "BGR3", "MJPG", "YUYV", "NV12": as the source gets its frames
};

// The clock a timestamp is on. Device times (V4L2 buffer time, libcamera's
// sensor timestamp, ALSA's hardware time) are all CLOCK_MONOTONIC; a file's
// frames carry the container's own time base, which starts at its first frame.
enum class FrameClock { Monotonic, Media };

const char *frameClockName(FrameClock clock);

struct Frame {
	cv::Mat image; // CV_8UC3 BGR, reused between reads when the size is unchanged
	std::vector<uint8_t> encoded; // the bytes as the device delivered them (MJPEG), else empty
	int64_t timestampNs = 0; // capture clock (CLOCK_MONOTONIC ns), or the take's recorded times
	int64_t index = 0;       // 0-based sequence number from the source
	FrameClock clock = FrameClock::Media;
	// The device's own frame counter (V4L2 buffer sequence): a dropped frame
	// shows as a gap. -1 when the source has none.
	int64_t sequence = -1;
};

// Bytes of one captured frame, owned by whoever holds the last reference. A
// device buffer's release (its destructor) hands it back to the driver, on
// whichever thread that happens and even after its source has closed.
class FrameBuffer
{
public:
	virtual ~FrameBuffer();
	virtual std::span<const uint8_t> bytes() const = 0;
};

// One frame before decoding: cheap to copy (a reference to the buffer).
struct CapturedFrame {
	std::shared_ptr<const FrameBuffer> buffer;
	int width = 0;
	int height = 0;
	std::string pixelFormat; // "MJPG", "YUYV", "NV12"
	int bytesPerLine = 0;    // row stride of raw formats (of the Y plane for NV12)
	int64_t timestampNs = 0;
	FrameClock clock = FrameClock::Monotonic;
	int64_t sequence = -1;
	int64_t index = 0; // 0-based count of frames delivered by the source
	// The first frame after the device was lost and reopened: the take has a hole here.
	bool discontinuity = false;

	std::span<const uint8_t> bytes() const
	{
		return buffer ? buffer->bytes() : std::span<const uint8_t>{};
	}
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

	// Live sources: true when grab() hands out frames as delivered, for
	// decoding on another thread.
	virtual bool grabs() const { return false; }
	// The next frame as delivered; timeoutMs < 0: the source's own timeout.
	// Unsupported unless grabs().
	virtual Result<CapturedFrame> grab(int timeoutMs = -1);
	// Ends a read or grab blocked in another thread (or the next one) with
	// ErrorCode::Timeout. Thread-safe. Sources that never wait for a device
	// have nothing to end.
	virtual void interrupt() {}
	// After DeviceLost: reopens the device, retrying until `timeoutMs` has
	// passed. Unsupported by sources that have no device.
	virtual Status reopen(int timeoutMs);
};

// Reads `source` from where it stands to its end into `frame` (reused), and
// hands each frame to `visit`, which returns true to go on and false to stop
// there. The read fault that ends it early is returned.
template <typename Visit>
Status forEachFrame(FrameSource &source, Frame &frame, Visit &&visit)
{
	for (;;) {
		Result<bool> got = source.read(frame);
		if (!got)
			return got.error();
		if (!*got || !visit(frame))
			return {};
	}
}

} // namespace th
