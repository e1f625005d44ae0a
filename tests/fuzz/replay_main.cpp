// The fuzz targets in the ordinary build: each file named on the command line
// (or in a folder named there) is one input, run once. This replays the seed
// corpora and every committed crash reproducer as part of the test suite; the
// libFuzzer build (TH_FUZZ=ON, bench/fuzz.sh) links libFuzzer's main instead.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

namespace fs = std::filesystem;

namespace {

int runOne(const fs::path &file)
{
	std::ifstream in(file, std::ios::binary);
	if (!in) {
		std::fprintf(stderr, "%s: cannot read\n", file.c_str());
		return 1;
	}
	const std::vector<char> bytes{ std::istreambuf_iterator<char>(in),
		                       std::istreambuf_iterator<char>() };
	LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t *>(bytes.data()), bytes.size());
	return 0;
}

} // namespace

int main(int argc, char **argv)
{
	int inputs = 0, faults = 0;
	for (int i = 1; i < argc; ++i) {
		const fs::path arg(argv[i]);
		std::error_code ec;
		if (fs::is_directory(arg, ec)) {
			std::vector<fs::path> files;
			for (const fs::directory_entry &e : fs::directory_iterator(arg))
				if (e.is_regular_file())
					files.push_back(e.path());
			std::sort(files.begin(), files.end());
			for (const fs::path &f : files) {
				faults += runOne(f);
				++inputs;
			}
		} else {
			faults += runOne(arg);
			++inputs;
		}
	}
	std::printf("%d inputs replayed\n", inputs);
	if (inputs == 0) {
		std::fprintf(stderr, "no inputs: name files or folders of inputs\n");
		return 1;
	}
	return faults == 0 ? 0 : 1;
}
