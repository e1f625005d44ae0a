#include "capture/mjpeg_decoder.h"

#include <cstring>

#include "capture/ffmpeg_util.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/error.h>
#include <libavutil/frame.h>
#include <libswscale/swscale.h>
}

namespace th {

MjpegDecoder::MjpegDecoder(AVCodecContext *codec, AVFrame *frame, AVPacket *packet)
        : codec_(codec), frame_(frame), packet_(packet)
{}

MjpegDecoder::~MjpegDecoder()
{
	sws_freeContext(sws_);
	av_packet_free(&packet_);
	av_frame_free(&frame_);
	avcodec_free_context(&codec_);
}

Result<std::unique_ptr<MjpegDecoder>> MjpegDecoder::create()
{
	const AVCodec *mjpeg = avcodec_find_decoder(AV_CODEC_ID_MJPEG);
	if (!mjpeg)
		return Error{ ErrorCode::Unsupported, "libavcodec has no MJPEG decoder" };
	AVCodecContext *codec = avcodec_alloc_context3(mjpeg);
	AVFrame *frame = av_frame_alloc();
	AVPacket *packet = av_packet_alloc();
	if (!codec || !frame || !packet) {
		avcodec_free_context(&codec);
		av_frame_free(&frame);
		av_packet_free(&packet);
		return Error{ ErrorCode::Internal, "MJPEG decoder: out of memory" };
	}
	// One thread: frames are small, and no threads are started per source.
	codec->thread_count = 1;
	// Fail on damaged data instead of concealing it.
	codec->err_recognition = AV_EF_EXPLODE;
	int err = avcodec_open2(codec, mjpeg, nullptr);
	if (err < 0) {
		avcodec_free_context(&codec);
		av_frame_free(&frame);
		av_packet_free(&packet);
		return Error{ ErrorCode::Internal,
			      "cannot open the MJPEG decoder: " + avErrorString(err) };
	}
	return std::unique_ptr<MjpegDecoder>(new MjpegDecoder(codec, frame, packet));
}

Status MjpegDecoder::decode(std::span<const uint8_t> jpeg, cv::Mat &bgr)
{
	if (jpeg.empty() || jpeg.size() > (size_t{ 1 } << 30))
		return Error{ ErrorCode::Corrupt,
			      "JPEG frame of " + std::to_string(jpeg.size()) + " bytes" };
	padded_.resize(jpeg.size() + AV_INPUT_BUFFER_PADDING_SIZE);
	std::memcpy(padded_.data(), jpeg.data(), jpeg.size());
	std::memset(padded_.data() + jpeg.size(), 0, AV_INPUT_BUFFER_PADDING_SIZE);

	av_packet_unref(packet_);
	packet_->data = padded_.data();
	packet_->size = static_cast<int>(jpeg.size());
	int err = avcodec_send_packet(codec_, packet_);
	packet_->data = nullptr;
	packet_->size = 0;
	if (err >= 0)
		err = avcodec_receive_frame(codec_, frame_);
	if (err < 0) {
		// A failed frame can leave the decoder holding state: start afresh.
		avcodec_flush_buffers(codec_);
		return Error{ ErrorCode::Corrupt,
			      "JPEG frame does not decode: " + avErrorString(err) };
	}
	if (frame_->decode_error_flags != 0 || (frame_->flags & AV_FRAME_FLAG_CORRUPT)) {
		av_frame_unref(frame_);
		return Error{ ErrorCode::Corrupt, "JPEG frame is damaged" };
	}

	const int w = frame_->width;
	const int h = frame_->height;
	bool fullRange = false;
	const auto src = static_cast<AVPixelFormat>(plainPixelFormat(frame_->format, fullRange));
	sws_ = sws_getCachedContext(sws_, w, h, src, w, h, AV_PIX_FMT_BGR24,
	                            SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT, nullptr,
	                            nullptr, nullptr);
	if (!sws_) {
		av_frame_unref(frame_);
		return Error{ ErrorCode::Unsupported, "no conversion to BGR from pixel format " +
			                                      std::to_string(frame_->format) };
	}
	if (fullRange) {
		// Source full range (JPEG), destination full range (RGB).
		int *invTable = nullptr;
		int *table = nullptr;
		int srcRange = 0, dstRange = 0, brightness = 0, contrast = 0, saturation = 0;
		sws_getColorspaceDetails(sws_, &invTable, &srcRange, &table, &dstRange, &brightness,
		                         &contrast, &saturation);
		sws_setColorspaceDetails(sws_, invTable, 1, table, dstRange, brightness, contrast,
		                         saturation);
	}
	bgr.create(h, w, CV_8UC3);
	uint8_t *dst[4] = { bgr.data, nullptr, nullptr, nullptr };
	const int dstStride[4] = { static_cast<int>(bgr.step[0]), 0, 0, 0 };
	sws_scale(sws_, frame_->data, frame_->linesize, 0, h, dst, dstStride);
	av_frame_unref(frame_);
	return {};
}

} // namespace th
