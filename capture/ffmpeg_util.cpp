#include "capture/ffmpeg_util.h"

extern "C" {
#include <libavutil/error.h>
#include <libavutil/pixfmt.h>
}

namespace th {

std::string avErrorString(int err)
{
	char buf[AV_ERROR_MAX_STRING_SIZE] = {};
	av_strerror(err, buf, sizeof(buf));
	return buf;
}

int plainPixelFormat(int format, bool &fullRange)
{
	fullRange = true;
	switch (format) {
	case AV_PIX_FMT_YUVJ420P:
		return AV_PIX_FMT_YUV420P;
	case AV_PIX_FMT_YUVJ422P:
		return AV_PIX_FMT_YUV422P;
	case AV_PIX_FMT_YUVJ444P:
		return AV_PIX_FMT_YUV444P;
	case AV_PIX_FMT_YUVJ440P:
		return AV_PIX_FMT_YUV440P;
	case AV_PIX_FMT_YUVJ411P:
		return AV_PIX_FMT_YUV411P;
	default:
		fullRange = false;
		return format;
	}
}

} // namespace th
