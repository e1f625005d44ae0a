#include "live/live_outputs.h"

#include "live/alsa_playback_sink.h"
#include "live/frame_sinks.h"
#include "live/mp4_sink.h"
#include "live/preview_window.h"

namespace th {

Result<std::vector<std::unique_ptr<LiveSink>>>
openLiveOutputs(const LiveOutputs &args, cv::Size size, double fps, const AudioFormat &audio)
{
	std::vector<std::unique_ptr<LiveSink>> sinks;
	if (!args.mp4.empty()) {
		Result<std::unique_ptr<Mp4Sink>> s = Mp4Sink::open(args.mp4, size, fps, audio);
		if (!s)
			return s.error();
		sinks.push_back(std::move(*s));
	}
	if (!args.frames.empty()) {
		Result<std::unique_ptr<FramesSink>> s = FramesSink::open(args.frames);
		if (!s)
			return s.error();
		sinks.push_back(std::move(*s));
	}
	if (!args.json.empty()) {
		Result<std::unique_ptr<JsonLinesSink>> s = JsonLinesSink::open(args.json);
		if (!s)
			return s.error();
		sinks.push_back(std::make_unique<JsonSink>(std::move(*s)));
	}
	if (!args.vmc.empty()) {
		Result<std::unique_ptr<VmcSender>> s = VmcSender::open(args.vmc);
		if (!s)
			return s.error();
		sinks.push_back(std::make_unique<VmcSink>(std::move(*s)));
	}
	if (!args.v4l2Out.empty()) {
		Result<std::unique_ptr<V4l2Output>> s =
		        V4l2Output::open(args.v4l2Out, size.width, size.height, fps);
		if (!s)
			return s.error();
		sinks.push_back(std::make_unique<V4l2OutSink>(std::move(*s)));
	}
	if (args.preview) {
		Result<std::unique_ptr<PreviewWindow>> s =
		        PreviewWindow::open(size, "talkinghead live");
		if (!s)
			return s.error();
		sinks.push_back(std::move(*s));
	}
	if (!args.play.empty()) {
		Result<std::unique_ptr<AlsaPlaybackSink>> s =
		        AlsaPlaybackSink::open(args.play, audio);
		if (!s)
			return s.error();
		sinks.push_back(std::move(*s));
	}
	return sinks;
}

} // namespace th
