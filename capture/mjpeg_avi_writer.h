#pragma once

// MJPEG in AVI, written with libavformat from JPEG bytes (a camera's, or our
// own encoder's) without re-encoding. OpenCV's VideoWriter cannot take
// pre-encoded frames, hence libavformat; with AVFMT_FLAG_BITEXACT the same
// frames always give the same file.

#include <cstdint>
#include <memory>
#include <span>

#include "platform/error.h"
#include "platform/file.h"

struct AVFormatContext;
struct AVPacket;

namespace th {

class MjpegAviWriter
{
public:
	static Result<std::unique_ptr<MjpegAviWriter>> create(const fs::path &path, int width,
	                                                      int height, double fps);
	~MjpegAviWriter(); // finishes the file (index and header) if finish() was not called
	MjpegAviWriter(const MjpegAviWriter &) = delete;
	MjpegAviWriter &operator=(const MjpegAviWriter &) = delete;

	// One frame; the caller checks that the bytes are a JPEG of the right size.
	Status write(std::span<const uint8_t> jpeg);
	// Hands what libavformat buffered to the kernel. An AVI cut off after a
	// flush (its header and index never written) still reads back, frame by
	// frame, up to the last whole frame: how a recording survives a kill.
	Status flush();
	Status finish();

	int64_t frames() const { return frames_; }
	const fs::path &path() const { return path_; }

private:
	MjpegAviWriter(const fs::path &path, AVFormatContext *context, AVPacket *packet);

	fs::path path_;
	AVFormatContext *context_;
	AVPacket *packet_;
	int64_t frames_ = 0;
	bool finished_ = false;
};

} // namespace th
