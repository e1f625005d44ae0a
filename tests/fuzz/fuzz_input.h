#pragma once

// The fuzz targets' input as a file. Most readers take a path, as the commands
// do, so the input is written to an in-memory file (memfd) and read back through
// its /proc/self/fd path, which opens like any regular file.

#include <cstddef>
#include <cstdint>
#include <string>

namespace th::fuzz {

class InputFile
{
public:
	InputFile();
	~InputFile();
	InputFile(const InputFile &) = delete;
	InputFile &operator=(const InputFile &) = delete;

	// Replaces the file's content with `data`; returns its path.
	const std::string &write(const uint8_t *data, size_t size);

private:
	int fd_;
	std::string path_;
};

// The one input file of this process (fuzz targets run one input at a time).
InputFile &inputFile();

} // namespace th::fuzz
