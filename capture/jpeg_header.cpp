#include "capture/jpeg_header.h"

namespace th {

// Written by hand: libjpeg's jpeg_read_header would do, but it reports errors
// through longjmp, and all we need is one marker walk (ITU T.81, B.1.1).
Result<JpegSize> jpegFrameSize(std::span<const uint8_t> jpeg)
{
	auto corrupt = [](const char *what) { return Error{ ErrorCode::Corrupt, what }; };
	if (jpeg.size() < 4 || jpeg[0] != 0xFF || jpeg[1] != 0xD8)
		return corrupt("not a JPEG image (no SOI marker)");
	size_t p = 2;
	while (p + 4 <= jpeg.size()) {
		if (jpeg[p] != 0xFF)
			return corrupt("JPEG marker expected");
		const uint8_t marker = jpeg[p + 1];
		if (marker == 0xFF) { // fill byte
			p++;
			continue;
		}
		if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {
			p += 2; // markers without a length
			continue;
		}
		if (marker == 0xD9 || marker == 0xDA)
			return corrupt("JPEG image has no frame header before its scan");
		const size_t length = size_t{ jpeg[p + 2] } << 8 | jpeg[p + 3];
		if (length < 2 || p + 2 + length > jpeg.size())
			return corrupt("JPEG segment runs past the end of the data");
		const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 &&
		                 marker != 0xC8 && marker != 0xCC;
		if (sof) {
			if (length < 8)
				return corrupt("JPEG frame header too short");
			JpegSize s;
			s.height = jpeg[p + 5] << 8 | jpeg[p + 6];
			s.width = jpeg[p + 7] << 8 | jpeg[p + 8];
			if (s.width == 0 || s.height == 0)
				return corrupt("JPEG frame header declares an empty image");
			return s;
		}
		p += 2 + length;
	}
	return corrupt("JPEG data ends before a frame header");
}

} // namespace th
