#include "capture/take_frame_source.h"

#include "capture/corpus_layout.h"
#include "capture/jpeg_header.h"
#include "capture/mjpeg_decoder.h"
#include "capture/video_packet_reader.h"
#include "platform/frames_csv.h"

namespace th {

TakeFrameSource::~TakeFrameSource() = default;

Result<std::unique_ptr<TakeFrameSource>>
TakeFrameSource::open(const Corpus &corpus, const std::string &id, const std::string &uri)
{
	Result<TakeInfo> take = corpus.readTake(id);
	if (!take)
		return take.error();
	const fs::path dir = corpus.takeDir(id);
	std::unique_ptr<TakeFrameSource> src(new TakeFrameSource());
	src->uri_ = uri.empty() ? takeUri(corpus.dir(), id) : uri;
	src->take_ = std::move(*take);
	src->videoPath_ = dir / corpus_file::kVideo;

	Result<std::vector<int64_t>> ts = readFramesCsv(dir / corpus_file::kFrames);
	if (!ts)
		return ts.error();
	if (static_cast<int64_t>(ts->size()) != src->take_.frameCount)
		return Error{ ErrorCode::Corrupt,
			      (dir / corpus_file::kFrames).string() + ": " +
			              std::to_string(ts->size()) + " rows, take.json says " +
			              std::to_string(src->take_.frameCount) + " frames" };
	src->timestamps_ = std::move(*ts);

	auto video = VideoPacketReader::open(src->videoPath_);
	if (!video)
		return video.error();
	if (!(*video)->isMjpeg())
		// Only MJPEG is written today; a lossless codec would be decoded by
		// libavcodec here when the recorder learns to write one.
		return Error{ ErrorCode::Unsupported,
			      src->videoPath_.string() + ": video codec " + (*video)->codecName() +
			              " is not supported for take replay (MJPEG only)" };
	src->video_ = std::move(*video);
	auto decoder = MjpegDecoder::create();
	if (!decoder)
		return decoder.error();
	src->decoder_ = std::move(*decoder);
	// The stream must have the corpus's frame size: a header that claims
	// another (a huge one, say) is refused before any frame is decoded.
	if (src->video_->width() != corpus.info().width ||
	    src->video_->height() != corpus.info().height)
		return Error{ ErrorCode::Corrupt,
			      src->videoPath_.string() + ": the video is " +
			              std::to_string(src->video_->width()) + "x" +
			              std::to_string(src->video_->height()) + ", the corpus " +
			              std::to_string(corpus.info().width) + "x" +
			              std::to_string(corpus.info().height) };
	src->format_.width = corpus.info().width;
	src->format_.height = corpus.info().height;
	src->format_.fps = corpus.info().fps;
	src->format_.pixelFormat = "MJPG";
	return src;
}

Result<bool> TakeFrameSource::read(Frame &frame)
{
	Result<bool> got = video_->next(frame.encoded);
	if (!got)
		return got;
	const int64_t count = frameCount();
	if (!*got) {
		if (next_ < count)
			return Error{ ErrorCode::Corrupt,
				      videoPath_.string() + ": video ends after " +
				              std::to_string(next_) + " frames, frames.csv has " +
				              std::to_string(count) };
		return false;
	}
	if (next_ >= count)
		return Error{ ErrorCode::Corrupt, videoPath_.string() + ": more frames than the " +
			                                  std::to_string(count) +
			                                  " in frames.csv" };
	// Each frame's own size is read from its JPEG header first: a frame that
	// claims another size is refused without decoding (and allocating) it.
	Result<JpegSize> size = jpegFrameSize(frame.encoded);
	if (!size)
		return size.error().withContext(videoPath_.string() + ": frame " +
		                                std::to_string(next_));
	if (size->width != format_.width || size->height != format_.height)
		return Error{ ErrorCode::Corrupt, videoPath_.string() + ": frame " +
			                                  std::to_string(next_) + " claims " +
			                                  std::to_string(size->width) + "x" +
			                                  std::to_string(size->height) + ", not " +
			                                  std::to_string(format_.width) + "x" +
			                                  std::to_string(format_.height) };
	if (Status s = decoder_->decode(frame.encoded, frame.image); !s)
		return s.error().withContext(videoPath_.string() + ": frame " +
		                             std::to_string(next_));
	if (frame.image.cols != format_.width || frame.image.rows != format_.height)
		return Error{ ErrorCode::Corrupt, videoPath_.string() + ": frame " +
			                                  std::to_string(next_) + " is " +
			                                  std::to_string(frame.image.cols) + "x" +
			                                  std::to_string(frame.image.rows) +
			                                  ", not " + std::to_string(format_.width) +
			                                  "x" + std::to_string(format_.height) };
	frame.index = next_;
	frame.timestampNs = timestamps_[static_cast<size_t>(next_)];
	next_++;
	return true;
}

} // namespace th
