#pragma once

// Frames from a video file (anything OpenCV's FFmpeg backend decodes) or from a
// folder of images taken in name order. Timestamps are index / fps on a clock
// that starts at 0 ns; fps is the container's, or 25 for image folders.

#include <memory>
#include <vector>

#include <opencv2/videoio.hpp>

#include "capture/frame_source.h"
#include "platform/file.h"

namespace th {

class FileFrameSource : public FrameSource
{
public:
	static constexpr double kImageFolderFps = 25;

	// `uri` is what uri() reports; empty: "file:<path>".
	static Result<std::unique_ptr<FileFrameSource>> open(const fs::path &path,
	                                                     const std::string &uri = {});

	const FrameFormat &format() const override { return format_; }
	Result<bool> read(Frame &frame) override;
	int64_t frameCount() const override { return frameCount_; }
	const std::string &uri() const override { return uri_; }
	// Frame slots of a video with no frame: frames that did not decode, or that
	// its time stamps skip (an edited clip); each is a gap in the indices.
	int64_t framesSkipped() const { return skipped_; }

private:
	FileFrameSource() = default;
	Result<bool> readImage(Frame &frame);
	Result<bool> readVideo(Frame &frame);

	// Frames in a row that may fail to decode before the video is taken to end.
	static constexpr int kMaxUndecodableRun = 250;

	fs::path path_;
	std::string uri_;
	FrameFormat format_;
	int64_t frameCount_ = -1;
	int64_t next_ = 0;
	double firstMs_ = -1; // the first frame's presentation time
	int64_t skipped_ = 0; // frames that did not decode
	cv::VideoCapture capture_;
	std::vector<fs::path> images_; // image-folder mode when not empty
};

} // namespace th
