// landmarks.csv and track.csv (one reader for both).

#include <cstdint>

#include "fuzz_input.h"
#include "platform/landmarks_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	(void)th::readLandmarksCsv(th::fuzz::inputFile().write(data, size));
	return 0;
}
