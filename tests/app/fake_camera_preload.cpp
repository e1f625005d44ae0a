// An LD_PRELOAD library that puts the fake V4L2 camera (tests/capture/
// fake_v4l2_device.h) at a device path inside an unmodified talkinghead
// binary, so that end-to-end tests run the real V4L2 backend (its open,
// ioctl, mmap and poll calls) against the fake. This is how the binary
// reaches the fake: no test hook in the product, only the C library's own
// interposition of these calls.
//
// Environment:
//   TH_FAKE_CAMERA_PATH    the device path served (default /dev/video-th0)
//   TH_FAKE_CAMERA_FRAMES  a folder of JPEG files served in name order, cycled
//                          (MJPG at their size); without it, the fake's pattern
//   TH_FAKE_CAMERA_FPS     the rate offered and paced (default 25)
//   TH_FAKE_CAMERA_VANISH  "AT_MS:FOR_MS": the camera vanishes AT_MS after it was
//                          first opened and comes back FOR_MS later
//
// Every call on a descriptor the fake handed out goes to the fake; the fake's
// own system calls (a thread-local flag marks them) and every other descriptor
// go to the C library.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdarg>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <dlfcn.h>
#include <fcntl.h>
#include <opencv2/imgcodecs.hpp>
#include <poll.h>
#include <sys/mman.h>

#include "fake_v4l2_device.h"

namespace {

thread_local bool inFake = false;

struct Guard {
	Guard() : was_(inFake) { inFake = true; }
	~Guard() { inFake = was_; }
	bool was_;
	Guard(const Guard &) = delete;
	Guard &operator=(const Guard &) = delete;
};

template <typename F>
F real(const char *name)
{
	return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

// Never destroyed: a library's destructor may close a descriptor after this
// library's statics would have been.
std::mutex &mutex()
{
	static std::mutex *m = new std::mutex;
	return *m;
}

std::set<int> &fakeFds()
{
	static std::set<int> *fds = new std::set<int>;
	return *fds;
}

bool isFakeFd(int fd)
{
	if (inFake)
		return false;
	std::lock_guard lock(mutex());
	return fakeFds().count(fd) > 0;
}

std::string cameraPath()
{
	const char *p = std::getenv("TH_FAKE_CAMERA_PATH");
	return p && *p ? p : "/dev/video-th0";
}

// Made (and configured from the environment) on the first open of its path.
th::test::FakeV4l2Device &camera()
{
	static th::test::FakeV4l2Device *device = [] {
		Guard guard;
		auto *d = new th::test::FakeV4l2Device();
		double fps = 25;
		if (const char *f = std::getenv("TH_FAKE_CAMERA_FPS"))
			fps = std::max(1.0, std::atof(f));
		std::vector<std::vector<uint8_t>> frames;
		if (const char *dir = std::getenv("TH_FAKE_CAMERA_FRAMES")) {
			std::vector<std::filesystem::path> files;
			std::error_code ec;
			for (const auto &e : std::filesystem::directory_iterator(dir, ec))
				if (e.path().extension() == ".jpg")
					files.push_back(e.path());
			std::sort(files.begin(), files.end());
			for (const auto &f : files) {
				std::ifstream in(f, std::ios::binary);
				frames.emplace_back(std::istreambuf_iterator<char>(in),
				                    std::istreambuf_iterator<char>());
			}
		}
		if (!frames.empty()) {
			const cv::Mat first = cv::imdecode(frames[0], cv::IMREAD_COLOR);
			d->setModes({ { V4L2_PIX_FMT_MJPEG,
			                { { first.cols, first.rows } },
			                { fps } } });
			d->setFrames(V4L2_PIX_FMT_MJPEG, std::move(frames));
		}
		d->setPaced(true);
		if (const char *v = std::getenv("TH_FAKE_CAMERA_VANISH")) {
			const int at = std::atoi(v);
			const char *colon = std::strchr(v, ':');
			const int span = colon ? std::atoi(colon + 1) : 1000;
			std::thread([d, at, span] {
				std::this_thread::sleep_for(std::chrono::milliseconds(at));
				d->vanish();
				std::this_thread::sleep_for(std::chrono::milliseconds(span));
				d->comeBack();
			}).detach();
		}
		return d;
	}();
	return *device;
}

int openFake(const char *path, int flags)
{
	Guard guard;
	const int fd = camera().open(path, flags);
	if (fd >= 0) {
		std::lock_guard lock(mutex());
		fakeFds().insert(fd);
	}
	return fd;
}

bool isCameraPath(const char *path)
{
	return !inFake && path && cameraPath() == path;
}

mode_t modeArg(int flags, va_list ap)
{
	return (flags & O_CREAT) || (flags & O_TMPFILE) == O_TMPFILE
	               ? static_cast<mode_t>(va_arg(ap, int))
	               : 0;
}

} // namespace

extern "C" {

__attribute__((visibility("default"))) int open(const char *path, int flags, ...)
{
	va_list ap;
	va_start(ap, flags);
	const mode_t mode = modeArg(flags, ap);
	va_end(ap);
	if (isCameraPath(path))
		return openFake(path, flags);
	static auto next = real<int (*)(const char *, int, ...)>("open");
	return next(path, flags, mode);
}

__attribute__((visibility("default"))) int open64(const char *path, int flags, ...)
{
	va_list ap;
	va_start(ap, flags);
	const mode_t mode = modeArg(flags, ap);
	va_end(ap);
	if (isCameraPath(path))
		return openFake(path, flags);
	static auto next = real<int (*)(const char *, int, ...)>("open64");
	return next(path, flags, mode);
}

__attribute__((visibility("default"))) int __open_2(const char *path, int flags)
{
	if (isCameraPath(path))
		return openFake(path, flags);
	static auto next = real<int (*)(const char *, int)>("__open_2");
	return next(path, flags);
}

__attribute__((visibility("default"))) int __open64_2(const char *path, int flags)
{
	if (isCameraPath(path))
		return openFake(path, flags);
	static auto next = real<int (*)(const char *, int)>("__open64_2");
	return next(path, flags);
}

__attribute__((visibility("default"))) int openat(int dirfd, const char *path, int flags, ...)
{
	va_list ap;
	va_start(ap, flags);
	const mode_t mode = modeArg(flags, ap);
	va_end(ap);
	if (isCameraPath(path))
		return openFake(path, flags);
	static auto next = real<int (*)(int, const char *, int, ...)>("openat");
	return next(dirfd, path, flags, mode);
}

__attribute__((visibility("default"))) int openat64(int dirfd, const char *path, int flags, ...)
{
	va_list ap;
	va_start(ap, flags);
	const mode_t mode = modeArg(flags, ap);
	va_end(ap);
	if (isCameraPath(path))
		return openFake(path, flags);
	static auto next = real<int (*)(int, const char *, int, ...)>("openat64");
	return next(dirfd, path, flags, mode);
}

__attribute__((visibility("default"))) int close(int fd)
{
	if (isFakeFd(fd)) {
		{
			std::lock_guard lock(mutex());
			fakeFds().erase(fd);
		}
		Guard guard;
		return camera().close(fd);
	}
	static auto next = real<int (*)(int)>("close");
	return next(fd);
}

__attribute__((visibility("default"))) int ioctl(int fd, unsigned long request, ...)
{
	va_list ap;
	va_start(ap, request);
	void *arg = va_arg(ap, void *);
	va_end(ap);
	if (isFakeFd(fd)) {
		Guard guard;
		return camera().ioctl(fd, request, arg);
	}
	static auto next = real<int (*)(int, unsigned long, ...)>("ioctl");
	return next(fd, request, arg);
}

__attribute__((visibility("default"))) void *mmap(void *addr, size_t length, int prot, int flags,
                                                  int fd, off_t offset)
{
	if (isFakeFd(fd)) {
		Guard guard;
		return camera().mmap(addr, length, prot, flags, fd, offset);
	}
	static auto next = real<void *(*)(void *, size_t, int, int, int, off_t)>("mmap");
	return next(addr, length, prot, flags, fd, offset);
}

__attribute__((visibility("default"))) void *mmap64(void *addr, size_t length, int prot, int flags,
                                                    int fd, off_t offset)
{
	if (isFakeFd(fd)) {
		Guard guard;
		return camera().mmap(addr, length, prot, flags, fd, offset);
	}
	static auto next = real<void *(*)(void *, size_t, int, int, int, off_t)>("mmap64");
	return next(addr, length, prot, flags, fd, offset);
}

__attribute__((visibility("default"))) int poll(struct pollfd *fds, nfds_t nfds, int timeout)
{
	bool fake = false;
	for (nfds_t i = 0; i < nfds && !fake; i++)
		fake = isFakeFd(fds[i].fd);
	if (fake) {
		Guard guard;
		return camera().poll(fds, nfds, timeout);
	}
	static auto next = real<int (*)(struct pollfd *, nfds_t, int)>("poll");
	return next(fds, nfds, timeout);
}

} // extern "C"
