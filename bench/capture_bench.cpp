// capture_bench: the capture thread's CPU per frame for 640x480 MJPEG at 30 fps,
// through the real V4L2 backend on the fake device (tests/capture), paced in
// real time: grab only (the buffer is handed back at once), grab plus decoding
// with TurboJPEG (capture/frame_decoder.h), and, for comparison, grab plus the
// libavcodec decoder the take reader uses (capture/mjpeg_decoder.h). CPU time
// is the thread's own (CLOCK_THREAD_CPUTIME_ID), so waiting in poll costs
// nothing; the fake's copy of each JPEG into its buffer is included, where a
// real camera's DMA would cost the CPU nothing. Prints one JSON object.
//
//   capture_bench [--frames N] [--unpaced]

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "capture/frame_decoder.h"
#include "capture/mjpeg_decoder.h"
#include "capture/v4l2_frame_source.h"
#include "fake_v4l2_device.h"

namespace th {
namespace {

int64_t clockNs(clockid_t id)
{
	timespec ts{};
	clock_gettime(id, &ts);
	return int64_t{ ts.tv_sec } * 1000000000 + ts.tv_nsec;
}

// Camera-like frames: textured, so that they compress as a face does (about
// 50-100 KB at quality 85) rather than as a flat test card.
std::vector<std::vector<uint8_t>> cameraFrames()
{
	std::vector<std::vector<uint8_t>> out;
	cv::RNG rng(12);
	for (int i = 0; i < 8; i++) {
		cv::Mat img(480, 640, CV_8UC3);
		rng.fill(img, cv::RNG::UNIFORM, 0, 255);
		cv::GaussianBlur(img, img, cv::Size(0, 0), 2.5);
		cv::circle(img, cv::Point(320 + 10 * i, 240), 120, cv::Scalar(90, 140, 200),
		           cv::FILLED);
		out.push_back(test::toJpeg(img, 85));
	}
	return out;
}

enum class Mode { GrabOnly, TurboJpeg, Libavcodec };

struct Figures {
	double cpuMsPerFrame = 0;
	double wallMsPerFrame = 0;
	int64_t frames = 0;
	int64_t dropped = 0;
};

Result<Figures> run(Mode mode, int frames, bool paced,
                    const std::vector<std::vector<uint8_t>> &jpegs)
{
	test::FakeV4l2Device fake;
	fake.setFrames(V4L2_PIX_FMT_MJPEG, jpegs);
	fake.setPaced(paced);
	V4l2Options o;
	o.width = 640;
	o.height = 480;
	o.fps = 30;
	o.pixelFormat = "MJPG";
	auto source = V4l2FrameSource::open(fake, "/dev/video0", o, "v4l2:/dev/video0");
	if (!source)
		return source.error();
	FrameDecoder turbo;
	auto avcodec = MjpegDecoder::create();
	if (!avcodec)
		return avcodec.error();
	cv::Mat bgr;
	// Warm up: the first frames allocate the image and the handle pool.
	for (int i = 0; i < 5; i++)
		if (Result<CapturedFrame> f = (*source)->grab(); !f)
			return f.error();
	const int64_t cpu0 = clockNs(CLOCK_THREAD_CPUTIME_ID);
	const int64_t wall0 = clockNs(CLOCK_MONOTONIC);
	for (int i = 0; i < frames; i++) {
		Result<CapturedFrame> f = (*source)->grab();
		if (!f)
			return f.error();
		if (mode == Mode::TurboJpeg) {
			if (Status s = turbo.decode(*f, bgr); !s)
				return s.error();
		} else if (mode == Mode::Libavcodec) {
			if (Status s = (*avcodec)->decode(f->bytes(), bgr); !s)
				return s.error();
		}
	}
	Figures out;
	out.cpuMsPerFrame = double(clockNs(CLOCK_THREAD_CPUTIME_ID) - cpu0) / 1e6 / frames;
	out.wallMsPerFrame = double(clockNs(CLOCK_MONOTONIC) - wall0) / 1e6 / frames;
	out.frames = frames;
	out.dropped = (*source)->stats().droppedFrames;
	return out;
}

} // namespace
} // namespace th

int main(int argc, char **argv)
{
	int frames = 150;
	bool paced = true;
	for (int i = 1; i < argc; i++) {
		if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc)
			frames = std::atoi(argv[++i]);
		else if (std::strcmp(argv[i], "--unpaced") == 0)
			paced = false;
		else {
			std::fprintf(stderr, "usage: capture_bench [--frames N] [--unpaced]\n");
			return 2;
		}
	}
	if (frames <= 0) {
		std::fprintf(stderr, "capture_bench: --frames must be positive\n");
		return 2;
	}
	const auto jpegs = th::cameraFrames();
	size_t bytes = 0;
	for (const auto &j : jpegs)
		bytes += j.size();
	const struct {
		const char *name;
		th::Mode mode;
	} modes[] = { { "grab", th::Mode::GrabOnly },
		      { "grab_decode_turbojpeg", th::Mode::TurboJpeg },
		      { "grab_decode_libavcodec", th::Mode::Libavcodec } };
	std::printf("{\n  \"format\": \"MJPG 640x480 at 30 fps\",\n  \"paced\": %s,\n"
	            "  \"mean_jpeg_bytes\": %zu,\n",
	            paced ? "true" : "false", bytes / jpegs.size());
	for (size_t m = 0; m < std::size(modes); m++) {
		th::Result<th::Figures> f = th::run(modes[m].mode, frames, paced, jpegs);
		if (!f) {
			std::fprintf(stderr, "capture_bench: %s\n", f.error().message().c_str());
			return 1;
		}
		std::printf("  \"%s\": { \"frames\": %lld, \"cpu_ms_per_frame\": %.4f, "
		            "\"wall_ms_per_frame\": %.3f, \"dropped\": %lld }%s\n",
		            modes[m].name, static_cast<long long>(f->frames), f->cpuMsPerFrame,
		            f->wallMsPerFrame, static_cast<long long>(f->dropped),
		            m + 1 < std::size(modes) ? "," : "");
	}
	std::printf("}\n");
	return 0;
}
