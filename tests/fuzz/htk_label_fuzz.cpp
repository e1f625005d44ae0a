// HTK label files (phones.lab): the text parser the reader uses.

#include <cstdint>
#include <string_view>

#include "platform/htk_label.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const std::string_view text(reinterpret_cast<const char *>(data), size);
	(void)th::parseHtkLabels(text, "fuzz.lab");
	return 0;
}
