// WAV files: the probe, the whole-file reader and the streaming reader (which
// libsndfile parses; what the project adds is the checking around it).

#include <array>
#include <cstdint>

#include "fuzz_input.h"
#include "platform/wav.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const std::string &path = th::fuzz::inputFile().write(data, size);
	(void)th::probeWav(path);
	(void)th::readWav(path);
	if (auto r = th::WavReader::open(path)) {
		std::array<int16_t, 4096> block;
		for (int i = 0; i < 64; ++i) {
			th::Result<size_t> n = (*r)->read(block);
			if (!n || *n == 0)
				break;
		}
	}
	return 0;
}
