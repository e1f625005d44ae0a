// The transcript readers: the input as a `corpus add --list` file
// (PATH<TAB>TRANSCRIPT lines), as a transcript file, and as the text that
// synthesis and the aligner split into words.

#include <cstdint>
#include <string>

#include "capture/take_list.h"
#include "fuzz_input.h"
#include "synth/speech/text_words.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const std::string &path = th::fuzz::inputFile().write(data, size);
	(void)th::readTakeList(path);
	(void)th::readTranscriptFile(path);
	const std::string text(reinterpret_cast<const char *>(data), size);
	(void)th::textWords(th::normaliseTranscript(text));
	return 0;
}
