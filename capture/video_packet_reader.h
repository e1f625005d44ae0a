#pragma once

// The compressed frames of a video file, packet by packet, through libavformat
// (no decoding): a take's video.avi gives back the MJPEG bytes that were stored.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"

struct AVFormatContext;
struct AVPacket;

namespace th {

class VideoPacketReader
{
public:
	static Result<std::unique_ptr<VideoPacketReader>> open(const fs::path &path);
	~VideoPacketReader();
	VideoPacketReader(const VideoPacketReader &) = delete;
	VideoPacketReader &operator=(const VideoPacketReader &) = delete;

	int width() const { return width_; }
	int height() const { return height_; }
	bool isMjpeg() const { return mjpeg_; }
	const std::string &codecName() const { return codecName_; }

	// The next packet of the video stream into `data`: true, or false at the end.
	Result<bool> next(std::vector<uint8_t> &data);

private:
	VideoPacketReader(const fs::path &path, AVFormatContext *context, AVPacket *packet,
	                  int stream);

	fs::path path_;
	AVFormatContext *context_;
	AVPacket *packet_;
	int stream_;
	int width_ = 0;
	int height_ = 0;
	bool mjpeg_ = false;
	std::string codecName_;
};

} // namespace th
