// The prompt-list reader of `record --prompts` (TEXT or ID<TAB>TEXT lines),
// from a file and from text.

#include <cstdint>
#include <string_view>

#include "capture/take_list.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const std::string &path = th::fuzz::inputFile().write(data, size);
	(void)th::readPromptList(path);
	(void)th::parsePromptList(std::string_view(reinterpret_cast<const char *>(data), size),
	                          "prompts");
	return 0;
}
