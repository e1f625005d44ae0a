#include "live/frame_sinks.h"

#include <chrono>
#include <system_error>

#include "platform/clock.h"

namespace th {

Result<std::unique_ptr<FramesSink>> FramesSink::open(const fs::path &dir)
{
	Result<std::unique_ptr<PngSequenceWriter>> pngs = PngSequenceWriter::open(dir);
	if (!pngs)
		return pngs.error();
	return std::unique_ptr<FramesSink>(new FramesSink(std::move(*pngs), dir));
}

Status FramesSink::consume(const OutputFrame &frame)
{
	return pngs_->writeFrame(frame.image);
}

Status JsonSink::consume(const OutputFrame &frame)
{
	const FaceEncoding &e = frame.face.encoding;
	JsonFrame j;
	j.sequence = frame.index;
	j.captureNs = frame.captureNs;
	j.sinkNs = monotonicNs();
	j.scale = e.pose.scale();
	j.angle = e.pose.angle();
	j.tx = e.pose.tx;
	j.ty = e.pose.ty;
	j.bs = std::span<const double>(e.bs.data(), static_cast<size_t>(e.bs.size()));
	j.ba = std::span<const double>(e.ba.data(), static_cast<size_t>(e.ba.size()));
	j.landmarks = std::span<const double>(frame.face.landmarks.data(),
	                                      static_cast<size_t>(frame.face.landmarks.size()));
	j.blendshapes = frame.face.blendshapes;
	j.confidence = frame.face.confidence;
	j.found = frame.face.found;
	j.liveWeight = frame.face.liveWeight;
	return out_->write(j);
}

Status VmcSink::consume(const OutputFrame &frame)
{
	VmcFrame v;
	v.seconds = frame.seconds;
	v.rollRadians = frame.poseAngle;
	v.blendshapes = frame.face.blendshapes;
	sender_->send(v);
	return {};
}

} // namespace th
