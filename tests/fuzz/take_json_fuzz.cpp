// A take's take.json (also read for partial takes).

#include <cstdint>

#include "capture/corpus.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	(void)th::readTakeJson(th::fuzz::inputFile().write(data, size));
	return 0;
}
