#include "capture/mjpeg_avi_writer.h"

#include <cmath>

extern "C" {
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/rational.h>
}

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(MjpegAvi)

namespace {

std::string avError(int err)
{
	char buf[AV_ERROR_MAX_STRING_SIZE] = {};
	av_strerror(err, buf, sizeof(buf));
	return buf;
}

} // namespace

MjpegAviWriter::MjpegAviWriter(const fs::path &path, AVFormatContext *context, AVPacket *packet)
        : path_(path), context_(context), packet_(packet)
{}

MjpegAviWriter::~MjpegAviWriter()
{
	if (Status s = finish(); !s)
		TH_LOG(MjpegAvi, Error) << s.error().message();
	av_packet_free(&packet_);
}

Result<std::unique_ptr<MjpegAviWriter>> MjpegAviWriter::create(const fs::path &path, int width,
                                                               int height, double fps)
{
	const std::string where = path.string() + ": ";
	if (width < 1 || height < 1 || width > 65535 || height > 65535 || !std::isfinite(fps) ||
	    fps <= 0 || fps > 1000)
		return Error{ ErrorCode::InvalidArgument, where + "unsupported video format " +
			                                          std::to_string(width) + "x" +
			                                          std::to_string(height) + " at " +
			                                          std::to_string(fps) + " fps" };

	AVFormatContext *ctx = nullptr;
	int err = avformat_alloc_output_context2(&ctx, nullptr, "avi", path.c_str());
	if (err < 0 || !ctx)
		return Error{ ErrorCode::Internal, where + "no AVI muxer: " + avError(err) };
	// No library version or other varying metadata in the file.
	ctx->flags |= AVFMT_FLAG_BITEXACT;

	auto fail = [&](ErrorCode code, const std::string &what, int e) {
		if (ctx->pb)
			avio_closep(&ctx->pb);
		avformat_free_context(ctx);
		return Error{ code, where + what + ": " + avError(e) };
	};

	AVStream *st = avformat_new_stream(ctx, nullptr);
	if (!st)
		return fail(ErrorCode::Internal, "cannot add a video stream", AVERROR(ENOMEM));
	st->codecpar->codec_type = AVMEDIA_TYPE_VIDEO;
	st->codecpar->codec_id = AV_CODEC_ID_MJPEG;
	st->codecpar->codec_tag = MKTAG('M', 'J', 'P', 'G');
	st->codecpar->width = width;
	st->codecpar->height = height;
	const AVRational rate = av_d2q(fps, 1'000'000);
	st->avg_frame_rate = rate;
	st->r_frame_rate = rate;
	st->time_base = av_inv_q(rate);

	err = avio_open(&ctx->pb, path.c_str(), AVIO_FLAG_WRITE);
	if (err < 0)
		return fail(ErrorCode::Io, "cannot create file", err);
	err = avformat_write_header(ctx, nullptr);
	if (err < 0)
		return fail(ErrorCode::Io, "cannot write AVI header", err);

	AVPacket *packet = av_packet_alloc();
	if (!packet)
		return fail(ErrorCode::Internal, "out of memory", AVERROR(ENOMEM));
	return std::unique_ptr<MjpegAviWriter>(new MjpegAviWriter(path, ctx, packet));
}

Status MjpegAviWriter::write(std::span<const uint8_t> jpeg)
{
	if (finished_)
		return Error{ ErrorCode::InvalidArgument, path_.string() + ": write after finish" };
	if (jpeg.empty() || jpeg.size() > (size_t{ 1 } << 30))
		return Error{ ErrorCode::InvalidArgument, path_.string() + ": frame of " +
			                                          std::to_string(jpeg.size()) +
			                                          " bytes" };
	AVStream *st = context_->streams[0];
	// The packet borrows the caller's bytes: av_write_frame (unlike the
	// interleaving variant) does not keep or free them.
	av_packet_unref(packet_);
	packet_->data = const_cast<uint8_t *>(jpeg.data());
	packet_->size = static_cast<int>(jpeg.size());
	packet_->stream_index = 0;
	packet_->flags = AV_PKT_FLAG_KEY;
	packet_->pts = av_rescale_q(frames_, av_inv_q(st->avg_frame_rate), st->time_base);
	packet_->dts = packet_->pts;
	packet_->duration = av_rescale_q(1, av_inv_q(st->avg_frame_rate), st->time_base);
	int err = av_write_frame(context_, packet_);
	packet_->data = nullptr;
	packet_->size = 0;
	if (err < 0)
		return Error{ ErrorCode::Io, path_.string() + ": cannot write frame " +
			                             std::to_string(frames_) + ": " +
			                             avError(err) };
	frames_++;
	return {};
}

Status MjpegAviWriter::flush()
{
	if (finished_)
		return {};
	avio_flush(context_->pb);
	if (context_->pb->error < 0)
		return Error{ ErrorCode::Io,
			      path_.string() + ": cannot write: " + avError(context_->pb->error) };
	return {};
}

Status MjpegAviWriter::finish()
{
	if (finished_)
		return {};
	finished_ = true;
	int err = av_write_trailer(context_);
	int closeErr = avio_closep(&context_->pb);
	avformat_free_context(context_);
	context_ = nullptr;
	if (err < 0)
		return Error{ ErrorCode::Io,
			      path_.string() + ": cannot write AVI index: " + avError(err) };
	if (closeErr < 0)
		return Error{ ErrorCode::Io,
			      path_.string() + ": cannot close: " + avError(closeErr) };
	return {};
}

} // namespace th
