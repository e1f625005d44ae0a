#pragma once

// Where rendered frames go, for every command that makes video: an MP4 file
// with its sound track (Mp4Writer), a folder of numbered PNG files
// (PngSequenceWriter), or several at once (FrameSinks), so that a frame is
// composed once whatever it is written to. The live process's sinks for
// these two outputs are built on the same writers.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "platform/error.h"
#include "platform/file.h"

namespace th {

class FrameSink
{
public:
	virtual ~FrameSink();

	// One BGR (CV_8UC3) frame; frame k of the sequence is shown at k / fps.
	virtual Status writeFrame(const cv::Mat &bgr) = 0;
	// Interleaved S16 samples of the sequence's sound: a PNG sequence drops
	// them, an MP4 opened without a sound track refuses them.
	virtual Status writeAudio(std::span<const int16_t> interleaved) = 0;
	// Finishes the output; calling it again is a no-op.
	virtual Status close() = 0;
};

// "frame_000042.png": frame 42 of a PNG sequence.
std::string frameFileName(int64_t index);
// Whether `name` is a PNG sequence's frame name (frame_, at least five digits
// (the width of earlier versions), .png): what a rerun may replace.
bool isFrameFileName(const std::string &name);

class PngSequenceWriter : public FrameSink
{
public:
	// Creates `dir` when missing. Frames are written atomically, numbered from 0.
	static Result<std::unique_ptr<PngSequenceWriter>> open(const fs::path &dir);

	Status writeFrame(const cv::Mat &bgr) override;
	Status writeAudio(std::span<const int16_t>) override { return {}; }
	Status close() override { return {}; }

	const fs::path &dir() const { return dir_; }
	int64_t framesWritten() const { return written_; }

private:
	explicit PngSequenceWriter(fs::path dir) : dir_(std::move(dir)) {}

	fs::path dir_;
	int64_t written_ = 0;
};

// Every frame and every sample to each sink, in the order added.
class FrameSinks : public FrameSink
{
public:
	void add(std::unique_ptr<FrameSink> sink) { sinks_.push_back(std::move(sink)); }
	bool empty() const { return sinks_.empty(); }

	Status writeFrame(const cv::Mat &bgr) override;
	Status writeAudio(std::span<const int16_t> interleaved) override;
	// Closes every sink, and reports the first fault.
	Status close() override;

private:
	std::vector<std::unique_ptr<FrameSink>> sinks_;
};

} // namespace th
