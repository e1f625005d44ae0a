// talkinghead devices: what can be captured from on this machine.

#include <cstdio>
#include <string>

#include "app/cli.h"
#include "capture/alsa_audio_source.h"
#include "capture/libcamera_frame_source.h"
#include "capture/v4l2_frame_source.h"

namespace th::cli {

namespace {

std::string rates(const std::vector<double> &fps)
{
	std::string out;
	for (double f : fps) {
		char buf[32];
		std::snprintf(buf, sizeof buf, "%s%g", out.empty() ? "" : "/", f);
		out += buf;
	}
	return out.empty() ? "?" : out;
}

void printV4l2(const V4l2DeviceList &list)
{
	std::printf("V4L2 cameras (v4l2:DEVICE?width=W&height=H&fps=F&format=MJPG|YUYV|NV12):\n");
	if (list.devices.empty())
		std::printf("  none: %s\n", list.reason.c_str());
	for (const V4l2DeviceInfo &d : list.devices) {
		std::printf("  v4l2:%s  %s (%s, %s)\n", d.path.c_str(), d.card.c_str(),
		            d.driver.c_str(), d.busInfo.c_str());
		for (const V4l2FormatInfo &f : d.formats) {
			std::printf("    %s  %s\n", f.fourcc.c_str(), f.description.c_str());
			for (const V4l2SizeInfo &s : f.sizes)
				std::printf("      %dx%d @ %s fps\n", s.width, s.height,
				            rates(s.fps).c_str());
		}
	}
	if (!list.devices.empty() && !list.reason.empty())
		std::printf("  (%s)\n", list.reason.c_str());
}

void printLibcamera(const LibcameraCameraList &list)
{
	std::printf("libcamera cameras (libcamera:ID or libcamera:INDEX):\n");
	if (list.cameras.empty())
		std::printf("  none: %s\n", list.reason.c_str());
	for (size_t i = 0; i < list.cameras.size(); i++)
		std::printf("  libcamera:%zu  %s%s%s\n", i, list.cameras[i].id.c_str(),
		            list.cameras[i].model.empty() ? "" : "  ",
		            list.cameras[i].model.c_str());
}

void printAlsa(const AlsaDeviceList &list)
{
	std::printf("ALSA capture devices (alsa:PCM?rate=48000&channels=1&period_ms=10), %d "
	            "sound card%s:\n",
	            list.cards, list.cards == 1 ? "" : "s");
	if (list.devices.empty() || list.cards == 0)
		std::printf("  %s%s\n", list.devices.empty() ? "none: " : "", list.reason.c_str());
	for (const AlsaDeviceInfo &d : list.devices)
		std::printf("  alsa:%s  %s\n", d.name.c_str(), d.description.c_str());
}

} // namespace

void addDevicesCommand(CLI::App &app, int &exitCode)
{
	CLI::App *cmd = addCommand(
	        app, "devices", "List the cameras and microphones to capture from",
	        "Lists V4L2 cameras with their formats, sizes and rates, libcamera cameras,\n"
	        "and ALSA capture devices, each with the URI that opens it (record, live,\n"
	        "track --video). Where a kind has none, it says so and why.");
	cmd->callback([&exitCode] {
		printV4l2(listV4l2Devices());
		printLibcamera(listLibcameraCameras());
		printAlsa(listAlsaCaptureDevices());
		exitCode = kExitOk;
	});
}

} // namespace th::cli
