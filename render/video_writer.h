#pragma once

// MP4 files of rendered frames with a sound track, through FFmpeg's libraries:
// H.264 video in yuv420p (libx264; FFmpeg's default MP4 video encoder where
// libx264 is absent) and AAC audio (FFmpeg's native encoder). What `synth`
// writes: the synthesised face with the espeak-ng speech it articulates.
//
// The file is written to a temporary sibling and renamed into place by
// close(), so a failed or abandoned render never leaves a partial MP4 behind.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "platform/error.h"
#include "platform/file.h"
#include "render/frame_sink.h"

struct AVCodecContext;
struct AVFormatContext;
struct AVFrame;
struct AVPacket;
struct AVStream;
struct SwsContext;

namespace th {

struct VideoFileFormat {
	int width = 0;  // even (4:2:0 chroma)
	int height = 0; // even
	double fps = 25;
	int audioRate = 0;     // Hz; 0: no audio stream
	int audioChannels = 0; // 1 or 2 with audio
	// x264's constant rate factor: 18 is visually lossless for faces.
	int crf = 18;
};

class Mp4Writer : public FrameSink
{
public:
	// Errors: InvalidArgument for a size that is not even and positive (at
	// most 8192), a frame rate outside (0, 240], an audio rate AAC does not
	// have or a channel count other than 1 or 2; NotFound when the folder does
	// not exist; Io when the file cannot be created; Unsupported when this
	// FFmpeg has no H.264 (nor MP4 video) or AAC encoder. Messages name the file.
	static Result<std::unique_ptr<Mp4Writer>> open(const fs::path &path,
	                                               const VideoFileFormat &format);
	// Without close(): the temporary file is removed, nothing appears at path.
	~Mp4Writer() override;

	Mp4Writer(const Mp4Writer &) = delete;
	Mp4Writer &operator=(const Mp4Writer &) = delete;

	// One BGR (CV_8UC3) frame of the file's size; frame k is shown at k / fps.
	Status writeFrame(const cv::Mat &bgr) override;
	// Interleaved S16 samples at the file's rate and channel count, appended to
	// the sound track (any number per call). InvalidArgument without audio.
	Status writeAudio(std::span<const int16_t> interleaved) override;
	// Flushes both encoders, finishes the MP4 and renames it into place.
	// Calling it again is a no-op; writing afterwards is InvalidArgument.
	Status close() override;

	const fs::path &path() const { return path_; }
	const VideoFileFormat &format() const { return format_; }
	// The video encoder in use ("libx264", or FFmpeg's fallback).
	const std::string &videoEncoder() const { return videoEncoder_; }
	int64_t framesWritten() const { return frames_; }
	int64_t audioFramesWritten() const { return audioFrames_; } // sample frames

private:
	Mp4Writer(const fs::path &path, const VideoFileFormat &format);

	Status openStreams();
	Status encode(AVCodecContext *codec, AVStream *stream, AVFrame *frame);
	Status encodeAudioFrames(bool flush);
	Error fault(ErrorCode code, const std::string &what, int avError = 0) const;
	void release();

	fs::path path_;
	fs::path tmpPath_;
	VideoFileFormat format_;
	std::string videoEncoder_;
	AVFormatContext *muxer_ = nullptr;
	AVCodecContext *video_ = nullptr;
	AVCodecContext *audio_ = nullptr;
	AVStream *videoStream_ = nullptr;
	AVStream *audioStream_ = nullptr;
	AVFrame *videoFrame_ = nullptr;
	AVFrame *audioFrame_ = nullptr;
	AVPacket *packet_ = nullptr;
	SwsContext *sws_ = nullptr;
	// Samples waiting for a whole AAC frame, one vector per channel (planar
	// float, what the native encoder takes).
	std::vector<std::vector<float>> pendingAudio_;
	int64_t frames_ = 0;
	int64_t audioFrames_ = 0;
	int64_t audioPts_ = 0; // samples handed to the encoder
	bool closed_ = false;
};

} // namespace th
