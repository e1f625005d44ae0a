#include "capture/v4l2_device.h"

#include <cerrno>

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

namespace th {

V4l2Device::~V4l2Device() = default;

ssize_t V4l2Device::write(int, const void *, size_t)
{
	errno = EINVAL;
	return -1;
}

namespace {

class KernelV4l2Device : public V4l2Device
{
public:
	int open(const char *path, int flags) override { return ::open(path, flags); }
	int close(int fd) override { return ::close(fd); }
	int ioctl(int fd, unsigned long request, void *arg) override
	{
		int r;
		do
			r = ::ioctl(fd, request, arg);
		while (r == -1 && errno == EINTR);
		return r;
	}
	void *mmap(void *addr, size_t length, int prot, int flags, int fd, off_t offset) override
	{
		return ::mmap(addr, length, prot, flags, fd, offset);
	}
	int munmap(void *addr, size_t length) override { return ::munmap(addr, length); }
	int poll(struct pollfd *fds, unsigned long nfds, int timeoutMs) override
	{
		return ::poll(fds, nfds, timeoutMs);
	}
	ssize_t write(int fd, const void *buf, size_t n) override
	{
		ssize_t r;
		do
			r = ::write(fd, buf, n);
		while (r == -1 && errno == EINTR);
		return r;
	}
};

} // namespace

V4l2Device &kernelV4l2Device()
{
	static KernelV4l2Device device;
	return device;
}

} // namespace th
