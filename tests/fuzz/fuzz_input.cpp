#include "fuzz_input.h"

#include <cstdio>
#include <cstdlib>

#include <sys/mman.h>
#include <unistd.h>

namespace th::fuzz {

InputFile::InputFile() : fd_(::memfd_create("th-fuzz-input", MFD_CLOEXEC))
{
	if (fd_ < 0) {
		std::perror("memfd_create");
		std::abort();
	}
	path_ = "/proc/self/fd/" + std::to_string(fd_);
}

InputFile::~InputFile()
{
	::close(fd_);
}

const std::string &InputFile::write(const uint8_t *data, size_t size)
{
	if (::ftruncate(fd_, 0) != 0 || ::lseek(fd_, 0, SEEK_SET) != 0) {
		std::perror("memfd reset");
		std::abort();
	}
	size_t done = 0;
	while (done < size) {
		const ssize_t n = ::write(fd_, data + done, size - done);
		if (n <= 0) {
			std::perror("memfd write");
			std::abort();
		}
		done += static_cast<size_t>(n);
	}
	return path_;
}

InputFile &inputFile()
{
	static InputFile file;
	return file;
}

} // namespace th::fuzz
