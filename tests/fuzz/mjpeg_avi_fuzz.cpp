// A take's video.avi as the packet reader opens it (libavformat demuxes; the
// project checks the stream and sizes each frame with its JPEG header parser).

#include <cstdint>
#include <span>
#include <vector>

#include "capture/jpeg_header.h"
#include "capture/video_packet_reader.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	auto reader = th::VideoPacketReader::open(th::fuzz::inputFile().write(data, size));
	if (!reader)
		return 0;
	std::vector<uint8_t> packet;
	for (int i = 0; i < 256; ++i) {
		th::Result<bool> more = (*reader)->next(packet);
		if (!more || !*more)
			break;
		(void)th::jpegFrameSize(std::span<const uint8_t>(packet));
	}
	return 0;
}
