// The JPEG header parser that sizes a camera's MJPEG frames before decoding.

#include <cstdint>
#include <span>

#include "capture/jpeg_header.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	(void)th::jpegFrameSize(std::span<const uint8_t>(data, size));
	return 0;
}
