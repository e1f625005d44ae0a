// The array files (face models, trajectories, codebooks): header JSON, shapes,
// offsets and sizes. The harness rewrites the trailing CRC-32 of each input so
// that mutations reach the parser beyond the checksum, which would refuse
// nearly all of them otherwise.

#include <cstdint>
#include <string>
#include <vector>

#include "platform/array_file.h"
#include "platform/file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	std::string bytes(reinterpret_cast<const char *>(data), size);
	if (bytes.size() >= 20) {
		const uint32_t crc = th::crc32(std::string_view(bytes.data(), bytes.size() - 4));
		for (int i = 0; i < 4; ++i)
			bytes[bytes.size() - 4 + static_cast<size_t>(i)] =
			        static_cast<char>((crc >> (8 * i)) & 0xff);
	}
	th::Result<th::ArrayFileReader> r =
	        th::ArrayFileReader::parse(std::move(bytes), "fuzz", "THFUZZ", 2);
	if (!r)
		return 0;
	for (const char *name : { "a", "b", "c" }) {
		std::vector<int64_t> any{ -1 }, any2{ -1, -1 };
		(void)r->f32(name, any);
		(void)r->f64(name, any2);
		(void)r->i32(name, any);
	}
	return 0;
}
