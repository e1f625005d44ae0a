#pragma once

// The frames of a recorded take: video.avi's MJPEG frames, both as stored
// (Frame::encoded, as a camera hands them over) and decoded, with the capture
// times from frames.csv.

#include <memory>
#include <vector>

#include "capture/corpus.h"
#include "capture/frame_source.h"

namespace th {

class MjpegDecoder;
class VideoPacketReader;

class TakeFrameSource : public FrameSource
{
public:
	// `uri` is what uri() reports; empty: "take:<corpus dir>/<id>".
	static Result<std::unique_ptr<TakeFrameSource>>
	open(const Corpus &corpus, const std::string &id, const std::string &uri = {});
	~TakeFrameSource() override;

	const FrameFormat &format() const override { return format_; }
	Result<bool> read(Frame &frame) override;
	int64_t frameCount() const override { return static_cast<int64_t>(timestamps_.size()); }
	const std::string &uri() const override { return uri_; }

	const TakeInfo &take() const { return take_; }
	const std::vector<int64_t> &timestamps() const { return timestamps_; }

private:
	TakeFrameSource() = default;

	std::string uri_;
	fs::path videoPath_;
	FrameFormat format_;
	TakeInfo take_;
	std::vector<int64_t> timestamps_;
	std::unique_ptr<VideoPacketReader> video_;
	std::unique_ptr<MjpegDecoder> decoder_;
	int64_t next_ = 0;
};

} // namespace th
