// Source URIs (v4l2:, libcamera:, alsa:, file:, take:) with their query
// parameters: the syntax, and the typed parameter readers the backends use.

#include <cstdint>
#include <string>

#include "capture/source_factory.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const std::string text(reinterpret_cast<const char *>(data), size);
	th::Result<th::SourceUri> uri = th::parseSourceUri(text);
	if (!uri)
		return 0;
	(void)uri->checkQueryKeys({ "width", "height", "fps", "format", "rate", "channels" });
	(void)uri->queryInt("width", 640, 1, 16384);
	(void)uri->queryNumber("fps", 30, 0.1, 1000);
	(void)uri->queryString("format", "mjpg");
	return 0;
}
