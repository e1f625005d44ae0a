// A corpus's corpus.json, opened as `Corpus::open` opens a corpus folder, and
// the take records it lists.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "capture/corpus.h"

namespace {

// A folder of this process's own, made once, whose corpus.json each input
// replaces.
const th::fs::path &corpusDir()
{
	static const th::fs::path dir = [] {
		std::string t = (th::fs::temp_directory_path() / "th-fuzz-corpus-XXXXXX").string();
		if (!::mkdtemp(t.data())) {
			std::perror("mkdtemp");
			std::abort();
		}
		return th::fs::path(t);
	}();
	return dir;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const th::fs::path &dir = corpusDir();
	{
		std::ofstream out(dir / "corpus.json", std::ios::binary | std::ios::trunc);
		out.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
	}
	th::Result<th::Corpus> corpus = th::Corpus::open(dir);
	if (corpus)
		for (const std::string &id : corpus->info().takes)
			(void)corpus->readTake(id);
	return 0;
}
