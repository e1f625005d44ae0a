// A take's frames.csv (frame timestamps).

#include <cstdint>

#include "fuzz_input.h"
#include "platform/frames_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	(void)th::readFramesCsv(th::fuzz::inputFile().write(data, size));
	return 0;
}
