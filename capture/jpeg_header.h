#pragma once

// The frame size a JPEG (or MJPEG frame) declares, read from its SOF marker
// without decoding, so a recorder can check a camera's bytes at no cost.

#include <cstdint>
#include <span>

#include "platform/error.h"

namespace th {

struct JpegSize {
	int width = 0;
	int height = 0;
};

Result<JpegSize> jpegFrameSize(std::span<const uint8_t> jpeg);

} // namespace th
