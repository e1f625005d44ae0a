#include "platform/file.h"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

namespace th {

namespace {

Error ioError(const fs::path &path, const char *what)
{
	return { ErrorCode::Io, path.string() + ": " + what + ": " + std::strerror(errno) };
}

void syncDirectory(const fs::path &dir)
{
	int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (fd >= 0) {
		::fsync(fd);
		::close(fd);
	}
}

const char *fileKind(mode_t mode)
{
	if (S_ISDIR(mode))
		return "a folder";
	if (S_ISLNK(mode))
		return "a symbolic link";
	if (S_ISFIFO(mode))
		return "a FIFO";
	if (S_ISCHR(mode) || S_ISBLK(mode))
		return "a device";
	if (S_ISSOCK(mode))
		return "a socket";
	return "not a regular file";
}

} // namespace

Status checkInputFile(const fs::path &path)
{
	struct stat st {
	};
	if (::stat(path.c_str(), &st) != 0) {
		if (errno == ENOENT)
			return Error{ ErrorCode::NotFound, path.string() + ": no such file" };
		return ioError(path, "cannot stat");
	}
	if (!S_ISREG(st.st_mode))
		return Error{ ErrorCode::InvalidArgument, path.string() + ": is " +
			                                          fileKind(st.st_mode) +
			                                          ", not a regular file" };
	return {};
}

Status checkOutputFile(const fs::path &path)
{
	struct stat st {
	};
	if (::lstat(path.c_str(), &st) != 0) {
		if (errno == ENOENT)
			return {};
		return ioError(path, "cannot stat");
	}
	if (!S_ISREG(st.st_mode))
		return Error{ ErrorCode::InvalidArgument,
			      path.string() + ": is " + fileKind(st.st_mode) +
			              "; an output only ever replaces a regular file" };
	return {};
}

Status checkOutputNotInput(const fs::path &output, std::span<const fs::path> inputs)
{
	std::error_code ec;
	const fs::path out = fs::absolute(output, ec).lexically_normal();
	for (const fs::path &in : inputs) {
		std::error_code ec2;
		const bool same = fs::equivalent(output, in, ec2) ||
		                  out == fs::absolute(in, ec2).lexically_normal();
		if (same)
			return Error{ ErrorCode::InvalidArgument,
				      output.string() + ": is also an input (" + in.string() +
				              "); choose another output" };
	}
	return {};
}

Result<std::string> readFile(const fs::path &path, uint64_t maxBytes)
{
	// O_NONBLOCK: opening a FIFO must not wait for a writer; a regular file
	// reads the same with or without it.
	int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
	if (fd < 0) {
		if (errno == ENOENT)
			return Error{ ErrorCode::NotFound, path.string() + ": no such file" };
		return ioError(path, "cannot open");
	}
	struct stat st {
	};
	if (::fstat(fd, &st) != 0) {
		Error e = ioError(path, "cannot stat");
		::close(fd);
		return e;
	}
	if (!S_ISREG(st.st_mode)) {
		::close(fd);
		return Error{ ErrorCode::InvalidArgument, path.string() + ": is " +
			                                          fileKind(st.st_mode) +
			                                          ", not a regular file" };
	}
	if (static_cast<uint64_t>(st.st_size) > maxBytes) {
		::close(fd);
		return Error{ ErrorCode::Corrupt, path.string() + ": file is " +
			                                  std::to_string(st.st_size) +
			                                  " bytes, more than the " +
			                                  std::to_string(maxBytes) + " allowed" };
	}
	std::string data(static_cast<size_t>(st.st_size), '\0');
	size_t done = 0;
	while (done < data.size()) {
		ssize_t n = ::read(fd, data.data() + done, data.size() - done);
		if (n < 0 && errno == EINTR)
			continue;
		if (n < 0) {
			Error e = ioError(path, "read failed");
			::close(fd);
			return e;
		}
		if (n == 0)
			break; // shrank while reading: return what is there
		done += static_cast<size_t>(n);
	}
	data.resize(done);
	::close(fd);
	return data;
}

fs::path temporarySibling(const fs::path &target)
{
	static std::atomic<unsigned> counter{ 0 };
	std::string name = "." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) +
	                   "-" + std::to_string(counter.fetch_add(1));
	return target.parent_path() / name;
}

Status commitRename(const fs::path &from, const fs::path &to)
{
	Status target = checkOutputFile(to);
	if (!target)
		return target;
	if (::rename(from.c_str(), to.c_str()) != 0)
		return ioError(to, "cannot rename temporary file into place");
	syncDirectory(to.parent_path());
	return {};
}

namespace {

// write(2) until every byte is written (a signal may end a write early).
bool writeAllBytes(int fd, std::string_view data)
{
	size_t done = 0;
	while (done < data.size()) {
		ssize_t n = ::write(fd, data.data() + done, data.size() - done);
		if (n < 0 && errno == EINTR)
			continue;
		if (n < 0)
			return false;
		done += static_cast<size_t>(n);
	}
	return true;
}

} // namespace

Result<AppendFile> AppendFile::create(const fs::path &path)
{
	if (Status s = checkOutputFile(path); !s)
		return s.error();
	int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
	if (fd < 0)
		return ioError(path, "cannot create");
	return AppendFile(path, fd);
}

AppendFile::AppendFile(AppendFile &&other) noexcept
        : path_(std::move(other.path_)), fd_(std::exchange(other.fd_, -1))
{}

AppendFile &AppendFile::operator=(AppendFile &&other) noexcept
{
	if (this != &other) {
		(void)close();
		path_ = std::move(other.path_);
		fd_ = std::exchange(other.fd_, -1);
	}
	return *this;
}

AppendFile::~AppendFile()
{
	(void)close();
}

Status AppendFile::append(std::string_view data)
{
	if (fd_ < 0)
		return Error{ ErrorCode::InvalidArgument, path_.string() + ": not open" };
	if (!writeAllBytes(fd_, data))
		return ioError(path_, "write failed");
	return {};
}

Status AppendFile::close()
{
	if (fd_ < 0)
		return {};
	const int fd = std::exchange(fd_, -1);
	if (::close(fd) != 0)
		return ioError(path_, "cannot close");
	return {};
}

Status writeFileAtomic(const fs::path &path, std::string_view data)
{
	fs::path tmp = temporarySibling(path);
	int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
	if (fd < 0)
		return ioError(path, "cannot create temporary file");
	if (!writeAllBytes(fd, data)) {
		Error e = ioError(path, "write failed");
		::close(fd);
		::unlink(tmp.c_str());
		return e;
	}
	if (::fsync(fd) != 0 || ::close(fd) != 0) {
		Error e = ioError(path, "cannot flush");
		::unlink(tmp.c_str());
		return e;
	}
	Status s = commitRename(tmp, path);
	if (!s)
		::unlink(tmp.c_str());
	return s;
}

Status createDirectories(const fs::path &path)
{
	std::error_code ec;
	fs::create_directories(path, ec);
	if (ec)
		return Error{ ErrorCode::Io,
			      path.string() + ": cannot create directory: " + ec.message() };
	return {};
}

uint32_t crc32(std::span<const uint8_t> data, uint32_t crc)
{
	// zlib takes uInt lengths; feed large buffers in pieces.
	uLong c = crc;
	const uint8_t *p = data.data();
	size_t left = data.size();
	while (left > 0) {
		uInt n = left > (1u << 30) ? (1u << 30) : static_cast<uInt>(left);
		c = ::crc32(c, p, n);
		p += n;
		left -= n;
	}
	return static_cast<uint32_t>(c);
}

uint32_t crc32(std::string_view data, uint32_t crc)
{
	return crc32(std::span(reinterpret_cast<const uint8_t *>(data.data()), data.size()), crc);
}

} // namespace th
