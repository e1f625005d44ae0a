#include "render/frame_sink.h"

#include <cstdio>

#include "tracking/contact_sheet.h"

namespace th {

FrameSink::~FrameSink() = default;

std::string frameFileName(int64_t index)
{
	char name[32];
	std::snprintf(name, sizeof(name), "frame_%06lld.png", static_cast<long long>(index));
	return name;
}

bool isFrameFileName(const std::string &name)
{
	if (name.size() < 15 || !name.starts_with("frame_") || !name.ends_with(".png"))
		return false;
	for (size_t i = 6; i + 4 < name.size(); ++i)
		if (name[i] < '0' || name[i] > '9')
			return false;
	return true;
}

Result<std::unique_ptr<PngSequenceWriter>> PngSequenceWriter::open(const fs::path &dir)
{
	if (Status s = createDirectories(dir); !s)
		return s.error();
	return std::unique_ptr<PngSequenceWriter>(new PngSequenceWriter(dir));
}

Status PngSequenceWriter::writeFrame(const cv::Mat &bgr)
{
	if (Status s = writePng(dir_ / frameFileName(written_), bgr); !s)
		return s;
	++written_;
	return {};
}

Status FrameSinks::writeFrame(const cv::Mat &bgr)
{
	for (const std::unique_ptr<FrameSink> &s : sinks_)
		if (Status w = s->writeFrame(bgr); !w)
			return w;
	return {};
}

Status FrameSinks::writeAudio(std::span<const int16_t> interleaved)
{
	for (const std::unique_ptr<FrameSink> &s : sinks_)
		if (Status w = s->writeAudio(interleaved); !w)
			return w;
	return {};
}

Status FrameSinks::close()
{
	Status first;
	for (const std::unique_ptr<FrameSink> &s : sinks_)
		if (Status c = s->close(); !c && first)
			first = c;
	return first;
}

} // namespace th
