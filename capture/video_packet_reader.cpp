#include "capture/video_packet_reader.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
}

namespace th {

namespace {

std::string avError(int err)
{
	char buf[AV_ERROR_MAX_STRING_SIZE] = {};
	av_strerror(err, buf, sizeof(buf));
	return buf;
}

// A bound on one compressed frame: far above any real MJPEG frame, far below
// what a garbled file could make us allocate.
constexpr int kMaxPacketBytes = 64 << 20;

} // namespace

VideoPacketReader::VideoPacketReader(const fs::path &path, AVFormatContext *context,
                                     AVPacket *packet, int stream)
        : path_(path), context_(context), packet_(packet), stream_(stream)
{
	const AVCodecParameters *par = context_->streams[stream_]->codecpar;
	width_ = par->width;
	height_ = par->height;
	mjpeg_ = par->codec_id == AV_CODEC_ID_MJPEG;
	codecName_ = avcodec_get_name(par->codec_id);
}

VideoPacketReader::~VideoPacketReader()
{
	av_packet_free(&packet_);
	avformat_close_input(&context_);
}

Result<std::unique_ptr<VideoPacketReader>> VideoPacketReader::open(const fs::path &path)
{
	std::error_code ec;
	if (!fs::is_regular_file(path, ec))
		return Error{ ErrorCode::NotFound, path.string() + ": no such file" };
	AVFormatContext *ctx = nullptr;
	int err = avformat_open_input(&ctx, path.c_str(), nullptr, nullptr);
	if (err < 0)
		return Error{ ErrorCode::Corrupt,
			      path.string() + ": not a readable video: " + avError(err) };
	int stream = av_find_best_stream(ctx, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
	if (stream < 0) {
		avformat_close_input(&ctx);
		return Error{ ErrorCode::Corrupt, path.string() + ": no video stream" };
	}
	if (ctx->streams[stream]->codecpar->width <= 0) {
		// Containers without sizes in their header need a look at the stream.
		err = avformat_find_stream_info(ctx, nullptr);
		if (err < 0 || ctx->streams[stream]->codecpar->width <= 0) {
			avformat_close_input(&ctx);
			return Error{ ErrorCode::Corrupt,
				      path.string() + ": video frame size unknown" };
		}
	}
	AVPacket *packet = av_packet_alloc();
	if (!packet) {
		avformat_close_input(&ctx);
		return Error{ ErrorCode::Internal, path.string() + ": out of memory" };
	}
	return std::unique_ptr<VideoPacketReader>(new VideoPacketReader(path, ctx, packet, stream));
}

Result<bool> VideoPacketReader::next(std::vector<uint8_t> &data)
{
	while (true) {
		av_packet_unref(packet_);
		int err = av_read_frame(context_, packet_);
		if (err == AVERROR_EOF)
			return false;
		if (err < 0)
			return Error{ ErrorCode::Corrupt,
				      path_.string() + ": cannot read a frame: " + avError(err) };
		if (packet_->stream_index != stream_)
			continue;
		if (packet_->size <= 0 || packet_->size > kMaxPacketBytes)
			return Error{ ErrorCode::Corrupt, path_.string() + ": frame of " +
				                                  std::to_string(packet_->size) +
				                                  " bytes" };
		// libavformat marks a packet the file ended inside of: a recording
		// that was cut off, whose last frame is not whole.
		if (packet_->flags & AV_PKT_FLAG_CORRUPT)
			return Error{ ErrorCode::Corrupt,
				      path_.string() +
				              ": a frame is cut short (the file ends inside it)" };
		data.assign(packet_->data, packet_->data + packet_->size);
		return true;
	}
}

} // namespace th
