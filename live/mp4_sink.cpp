#include "live/mp4_sink.h"

#include <algorithm>
#include <cmath>
#include <span>

namespace th {

namespace {

// A dropped stretch longer than this is a jump of the source's clock (a
// reopened camera, a new take), not frames to repeat: the time line re-anchors.
constexpr double kMaxHoldSeconds = 10;

// Audio kept while waiting for the first frame: more than the pipeline's
// start-up takes.
constexpr int kPendingSeconds = 10;

} // namespace

Result<std::unique_ptr<Mp4Sink>> Mp4Sink::open(const fs::path &path, cv::Size size, double fps,
                                               const AudioFormat &audio)
{
	VideoFileFormat format;
	format.width = size.width;
	format.height = size.height;
	format.fps = fps;
	format.audioRate = audio.sampleRate;
	format.audioChannels = audio.sampleRate > 0 ? audio.channels : 0;
	Result<std::unique_ptr<Mp4Writer>> w = Mp4Writer::open(path, format);
	if (!w)
		return w.error();
	return std::unique_ptr<Mp4Sink>(
	        new Mp4Sink(std::move(*w), format, "--out " + path.string()));
}

Mp4Sink::Mp4Sink(std::unique_ptr<Mp4Writer> writer, const VideoFileFormat &format, std::string name)
        : writer_(std::move(writer)), format_(format), name_(std::move(name))
{
	last_.create(format.height, format.width, CV_8UC3);
	if (format.audioRate > 0) {
		// Written once, so that its pages are in before the first frame:
		// the backlog reaches its deepest whenever the video stalls.
		pending_.assign(static_cast<size_t>(kPendingSeconds * format.audioRate *
		                                    format.audioChannels),
		                0);
		pending_.clear();
		silence_.assign(static_cast<size_t>(format.audioRate / 10 * format.audioChannels),
		                0);
	}
}

Status Mp4Sink::consume(const OutputFrame &frame)
{
	if (frame.image.cols != format_.width || frame.image.rows != format_.height)
		return Error{ ErrorCode::InvalidArgument,
			      writer_->path().string() + ": a frame of " +
			              std::to_string(frame.image.cols) + "x" +
			              std::to_string(frame.image.rows) + " in a " +
			              std::to_string(format_.width) + "x" +
			              std::to_string(format_.height) + " video" };
	if (!anchored_) {
		t0Ns_ = frame.timestampNs;
		anchored_ = true;
		if (!pending_.empty() || pendingFirstFrame_ != 0) {
			AudioBlock early;
			early.samples.swap(pending_);
			early.timestampNs = pendingTimestampNs_;
			early.firstFrame = pendingFirstFrame_;
			Status s = placeAudio(early);
			early.samples.swap(pending_);
			pending_.clear();
			if (!s)
				return s;
		}
	}
	int64_t slot =
	        std::llround(static_cast<double>(frame.timestampNs - t0Ns_) * 1e-9 * format_.fps);
	if (slot - framesWritten_ > static_cast<int64_t>(kMaxHoldSeconds * format_.fps) ||
	    slot < framesWritten_ - 1) {
		// The clock jumped: this frame is the next one.
		t0Ns_ = frame.timestampNs -
		        std::llround(static_cast<double>(framesWritten_) / format_.fps * 1e9);
		slot = framesWritten_;
	}
	if (slot < framesWritten_)
		return {}; // two frames for one slot: the first stays
	for (; framesWritten_ < slot; ++framesWritten_, ++repeated_)
		if (Status s = writer_->writeFrame(last_); !s)
			return s;
	if (Status s = writer_->writeFrame(frame.image); !s)
		return s;
	frame.image.copyTo(last_);
	++framesWritten_;
	return {};
}

Status Mp4Sink::consumeAudio(const AudioBlock &block)
{
	if (anchored_)
		return placeAudio(block);
	// Before the first frame: keep it (in storage reserved at open) until the
	// time line is fixed.
	if (pending_.empty()) {
		pendingTimestampNs_ = block.timestampNs;
		pendingFirstFrame_ = block.firstFrame;
	}
	const int64_t expected =
	        pendingFirstFrame_ + static_cast<int64_t>(pending_.size()) / format_.audioChannels;
	if (block.firstFrame != expected ||
	    pending_.size() + block.samples.size() > pending_.capacity()) {
		// A gap, or too much: restart the pending audio from this block (the
		// older audio would precede the video anyway).
		pending_.clear();
		pendingTimestampNs_ = block.timestampNs;
		pendingFirstFrame_ = block.firstFrame;
	}
	const size_t room = pending_.capacity() - pending_.size();
	pending_.insert(pending_.end(), block.samples.begin(),
	                block.samples.begin() +
	                        static_cast<std::ptrdiff_t>(std::min(room, block.samples.size())));
	return {};
}

Status Mp4Sink::placeAudio(const AudioBlock &block)
{
	const int channels = format_.audioChannels;
	if (!audioAnchored_) {
		// The block's first sample sits at its time stamp on the video's clock;
		// later blocks follow by sample index, which counts lost samples too.
		const int64_t at = std::llround(static_cast<double>(block.timestampNs - t0Ns_) *
		                                1e-9 * format_.audioRate);
		audioBase_ = at - block.firstFrame;
		audioAnchored_ = true;
	}
	int64_t start = audioBase_ + block.firstFrame;
	std::span<const int16_t> samples(block.samples);
	if (start < audioWritten_) {
		// Before the file's start, or overlapping what is written: cut.
		const int64_t skip = std::min<int64_t>(
		        audioWritten_ - start, static_cast<int64_t>(samples.size()) / channels);
		samples = samples.subspan(static_cast<size_t>(skip * channels));
		start += skip;
	}
	if (samples.empty())
		return {};
	if (Status s = writeSilence(start - audioWritten_); !s)
		return s;
	if (Status s = writer_->writeAudio(samples); !s)
		return s;
	audioWritten_ += static_cast<int64_t>(samples.size()) / channels;
	return {};
}

Status Mp4Sink::writeSilence(int64_t frames)
{
	const int64_t per = static_cast<int64_t>(silence_.size()) / format_.audioChannels;
	while (frames > 0) {
		const int64_t n = std::min(frames, per);
		if (Status s = writer_->writeAudio(std::span<const int16_t>(silence_).first(
		            static_cast<size_t>(n * format_.audioChannels)));
		    !s)
			return s;
		audioWritten_ += n;
		frames -= n;
	}
	return {};
}

Status Mp4Sink::finish()
{
	if (format_.audioRate > 0) {
		// The sound track as long as the picture: silence where the audio
		// ended early (or never came).
		const int64_t videoEnd = std::llround(static_cast<double>(framesWritten_) /
		                                      format_.fps * format_.audioRate);
		if (Status s = writeSilence(videoEnd - audioWritten_); !s)
			return s;
	}
	return writer_->close();
}

} // namespace th
