#include "render/frame_outputs.h"

namespace th {

Result<FrameSinks> openFrameOutputs(const fs::path &video, const fs::path &frames,
                                    const VideoFileFormat &format)
{
	FrameSinks sinks;
	if (!video.empty()) {
		Result<std::unique_ptr<Mp4Writer>> w = Mp4Writer::open(video, format);
		if (!w)
			return w.error();
		sinks.add(std::move(*w));
	}
	if (!frames.empty()) {
		Result<std::unique_ptr<PngSequenceWriter>> pngs = PngSequenceWriter::open(frames);
		if (!pngs)
			return pngs.error();
		sinks.add(std::move(*pngs));
	}
	return sinks;
}

} // namespace th
