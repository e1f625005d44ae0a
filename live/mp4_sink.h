#pragma once

// The `--out FILE.mp4` sink: the frames with the captured sound, in sync. Each
// frame is placed on the file's constant-rate time line by its capture time
// stamp, so a frame the pipeline dropped is filled by repeating the one before
// (the picture holds, as it did on screen) and the video never drifts from the
// audio. Audio blocks are placed by their first sample's index on the same time
// line, so a gap (an overrun) is filled with silence rather than shifting what
// follows. The file appears only when finished: finish() after a stop or the end
// of the source leaves a playable MP4.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "capture/audio_source.h"
#include "live/live_sink.h"
#include "platform/file.h"
#include "render/video_writer.h"

namespace th {

class Mp4Sink : public LiveSink
{
public:
	// `audio.sampleRate` 0: no sound track.
	static Result<std::unique_ptr<Mp4Sink>> open(const fs::path &path, cv::Size size,
	                                             double fps, const AudioFormat &audio);

	const std::string &name() const override { return name_; }
	Status consume(const OutputFrame &frame) override;
	bool wantsAudio() const override { return format_.audioRate > 0; }
	Status consumeAudio(const AudioBlock &block) override;
	Status finish() override;

	int64_t framesWritten() const { return framesWritten_; }
	// Frames written again to fill a slot the pipeline dropped.
	int64_t framesRepeated() const { return repeated_; }
	int64_t audioFramesWritten() const { return audioWritten_; }

private:
	Mp4Sink(std::unique_ptr<Mp4Writer> writer, const VideoFileFormat &format, std::string name);
	Status placeAudio(const AudioBlock &block);
	Status writeSilence(int64_t frames);

	std::unique_ptr<Mp4Writer> writer_;
	VideoFileFormat format_;
	std::string name_;
	cv::Mat last_;      // the last frame, to repeat into a dropped slot
	int64_t t0Ns_ = -1; // time stamp of the file's first frame
	bool anchored_ = false;
	int64_t framesWritten_ = 0; // video frames in the file
	int64_t repeated_ = 0;
	int64_t audioWritten_ = 0; // sample frames in the file
	bool audioAnchored_ = false;
	int64_t audioBase_ = 0; // file sample index of a block's firstFrame 0
	// Audio that came before the first frame fixed the time line.
	std::vector<int16_t> pending_;
	int64_t pendingTimestampNs_ = 0;
	int64_t pendingFirstFrame_ = 0;
	std::vector<int16_t> silence_;
};

} // namespace th
