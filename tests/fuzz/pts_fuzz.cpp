// .pts landmark files, through the reader's own file path.

#include <cstdint>

#include "fuzz_input.h"
#include "platform/pts.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	(void)th::readPts(th::fuzz::inputFile().write(data, size));
	return 0;
}
