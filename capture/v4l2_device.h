#pragma once

// The system calls the V4L2 backends make (capture, and output to a virtual
// webcam), behind one small interface, so that the same negotiation and buffer
// code runs against the kernel and against a fake device in tests. The calls
// keep the kernel's conventions: -1 with errno set on failure (MAP_FAILED for
// mmap).

#include <cstddef>

#include <sys/types.h>

struct pollfd;

namespace th {

class V4l2Device
{
public:
	virtual ~V4l2Device();

	virtual int open(const char *path, int flags) = 0;
	virtual int close(int fd) = 0;
	virtual int ioctl(int fd, unsigned long request, void *arg) = 0;
	virtual void *mmap(void *addr, size_t length, int prot, int flags, int fd,
	                   off_t offset) = 0;
	virtual int munmap(void *addr, size_t length) = 0;
	// Polls `fds`, which may hold descriptors that are not the device's (an
	// eventfd that ends a blocked wait from another thread).
	virtual int poll(struct pollfd *fds, unsigned long nfds, int timeoutMs) = 0;
	// Writes one frame to an output device (write(2) I/O). Not pure, so that a
	// capture-only device need not implement it: by default it fails with EINVAL,
	// as a driver without V4L2_CAP_READWRITE does.
	virtual ssize_t write(int fd, const void *buf, size_t n);
};

// The kernel's V4L2: the plain system calls (ioctl retried on EINTR).
V4l2Device &kernelV4l2Device();

} // namespace th
