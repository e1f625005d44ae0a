#include "render/video_writer.h"

#include <algorithm>
#include <cmath>
#include <mutex>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/channel_layout.h>
#include <libavutil/error.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(Mp4Writer)

namespace {

std::string avErrorText(int err)
{
	char buf[AV_ERROR_MAX_STRING_SIZE] = {};
	av_strerror(err, buf, sizeof(buf));
	return buf;
}

// FFmpeg's log is process-wide and prints at INFO by default: libx264's
// capability line and closing statistics on every file. Warnings still show.
void quietenFfmpeg()
{
	static std::once_flag once;
	std::call_once(once, [] {
		if (av_log_get_level() > AV_LOG_WARNING)
			av_log_set_level(AV_LOG_WARNING);
	});
}

template <typename T>
bool listed(const T *list, T value, T end)
{
	if (!list)
		return true; // the codec does not say: anything goes
	for (; *list != end; ++list)
		if (*list == value)
			return true;
	return false;
}

} // namespace

Mp4Writer::Mp4Writer(const fs::path &path, const VideoFileFormat &format)
        : path_(path), tmpPath_(temporarySibling(path)), format_(format)
{}

Mp4Writer::~Mp4Writer()
{
	if (!closed_)
		TH_LOG(Mp4Writer, Debug) << path_.string() << ": not closed, discarded";
	release();
	if (!tmpPath_.empty()) {
		std::error_code ec;
		fs::remove(tmpPath_, ec);
	}
}

Error Mp4Writer::fault(ErrorCode code, const std::string &what, int avError) const
{
	return Error(code, path_.string() + ": " + what +
	                           (avError < 0 ? ": " + avErrorText(avError) : std::string()));
}

void Mp4Writer::release()
{
	if (muxer_) {
		if (muxer_->pb)
			avio_closep(&muxer_->pb);
		avformat_free_context(muxer_);
		muxer_ = nullptr;
	}
	avcodec_free_context(&video_);
	avcodec_free_context(&audio_);
	av_frame_free(&videoFrame_);
	av_frame_free(&audioFrame_);
	av_packet_free(&packet_);
	sws_freeContext(sws_);
	sws_ = nullptr;
	videoStream_ = audioStream_ = nullptr;
}

Result<std::unique_ptr<Mp4Writer>> Mp4Writer::open(const fs::path &path,
                                                   const VideoFileFormat &format)
{
	const std::string where = path.string() + ": ";
	if (format.width < 2 || format.height < 2 || format.width > 8192 || format.height > 8192 ||
	    format.width % 2 || format.height % 2)
		return Error(ErrorCode::InvalidArgument,
		             where + "a 4:2:0 video needs an even size up to 8192, not " +
		                     std::to_string(format.width) + "x" +
		                     std::to_string(format.height));
	// Below 1 fps av_d2q's rational (and so the encoder's time base) rounds to
	// zero, which FFmpeg reports only as "timebase is not set".
	if (!std::isfinite(format.fps) || format.fps < 1 || format.fps > 240)
		return Error(ErrorCode::InvalidArgument, where + "frame rate " +
		                                                 std::to_string(format.fps) +
		                                                 " fps is outside [1, 240]");
	if (format.audioRate < 0 ||
	    (format.audioRate > 0 && format.audioChannels != 1 && format.audioChannels != 2))
		return Error(ErrorCode::InvalidArgument,
		             where + "audio needs a rate and 1 or 2 channels, not " +
		                     std::to_string(format.audioRate) + " Hz with " +
		                     std::to_string(format.audioChannels) + " channels");
	if (format.crf < 0 || format.crf > 51)
		return Error(ErrorCode::InvalidArgument, where + "crf must lie in [0, 51]");
	const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
	std::error_code ec;
	if (!fs::is_directory(parent, ec))
		return Error(ErrorCode::NotFound,
		             where + "folder " + parent.string() + " does not exist");

	quietenFfmpeg();
	std::unique_ptr<Mp4Writer> writer(new Mp4Writer(path, format));
	if (Status s = writer->openStreams(); !s)
		return s.error(); // the destructor removes what was begun
	return writer;
}

Status Mp4Writer::openStreams()
{
	int err = avformat_alloc_output_context2(&muxer_, nullptr, "mp4", tmpPath_.c_str());
	if (err < 0 || !muxer_)
		return fault(ErrorCode::Unsupported, "this FFmpeg has no MP4 muxer", err);
	const bool globalHeader = muxer_->oformat->flags & AVFMT_GLOBALHEADER;

	// Video: libx264 when FFmpeg has it, else whatever encodes H.264, else
	// the muxer's own default (MPEG-4 part 2).
	const AVCodec *vcodec = avcodec_find_encoder_by_name("libx264");
	if (!vcodec)
		vcodec = avcodec_find_encoder(AV_CODEC_ID_H264);
	if (!vcodec)
		vcodec = avcodec_find_encoder(muxer_->oformat->video_codec);
	if (!vcodec)
		return fault(ErrorCode::Unsupported, "this FFmpeg has no MP4 video encoder");
	if (!listed(vcodec->pix_fmts, AV_PIX_FMT_YUV420P, AV_PIX_FMT_NONE))
		return fault(ErrorCode::Unsupported,
		             std::string("encoder ") + vcodec->name + " does not take yuv420p");
	videoEncoder_ = vcodec->name;
	video_ = avcodec_alloc_context3(vcodec);
	if (!video_)
		return fault(ErrorCode::Internal, "out of memory");
	const AVRational rate = av_d2q(format_.fps, 100000);
	video_->width = format_.width;
	video_->height = format_.height;
	video_->pix_fmt = AV_PIX_FMT_YUV420P;
	video_->time_base = av_inv_q(rate);
	video_->framerate = rate;
	video_->gop_size = std::max(1, static_cast<int>(std::lround(2 * format_.fps)));
	// What libswscale produces from BGR: BT.601 in limited range.
	video_->colorspace = AVCOL_SPC_SMPTE170M;
	video_->color_primaries = AVCOL_PRI_SMPTE170M;
	video_->color_trc = AVCOL_TRC_SMPTE170M;
	video_->color_range = AVCOL_RANGE_MPEG;
	if (globalHeader)
		video_->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
	AVDictionary *options = nullptr;
	if (videoEncoder_ == "libx264") {
		av_dict_set(&options, "preset", "veryfast", 0);
		av_dict_set_int(&options, "crf", format_.crf, 0);
	} else {
		video_->flags |= AV_CODEC_FLAG_QSCALE;
		video_->global_quality = FF_QP2LAMBDA * 3;
	}
	err = avcodec_open2(video_, vcodec, &options);
	av_dict_free(&options);
	if (err < 0)
		return fault(ErrorCode::Unsupported, "cannot open video encoder " + videoEncoder_,
		             err);
	videoStream_ = avformat_new_stream(muxer_, nullptr);
	if (!videoStream_)
		return fault(ErrorCode::Internal, "cannot add a video stream");
	err = avcodec_parameters_from_context(videoStream_->codecpar, video_);
	if (err < 0)
		return fault(ErrorCode::Internal, "cannot describe the video stream", err);
	videoStream_->time_base = video_->time_base;
	videoStream_->avg_frame_rate = rate;

	videoFrame_ = av_frame_alloc();
	packet_ = av_packet_alloc();
	if (!videoFrame_ || !packet_)
		return fault(ErrorCode::Internal, "out of memory");
	videoFrame_->format = AV_PIX_FMT_YUV420P;
	videoFrame_->width = format_.width;
	videoFrame_->height = format_.height;
	if ((err = av_frame_get_buffer(videoFrame_, 0)) < 0)
		return fault(ErrorCode::Internal, "cannot allocate a video frame", err);
	sws_ = sws_getContext(format_.width, format_.height, AV_PIX_FMT_BGR24, format_.width,
	                      format_.height, AV_PIX_FMT_YUV420P, SWS_BICUBIC, nullptr, nullptr,
	                      nullptr);
	if (!sws_)
		return fault(ErrorCode::Internal, "libswscale cannot convert BGR to yuv420p");

	if (format_.audioRate > 0) {
		const AVCodec *acodec = avcodec_find_encoder_by_name("aac");
		if (!acodec)
			return fault(ErrorCode::Unsupported, "this FFmpeg has no AAC encoder");
		if (!listed(acodec->supported_samplerates, format_.audioRate, 0))
			return fault(ErrorCode::InvalidArgument,
			             "AAC has no sample rate of " +
			                     std::to_string(format_.audioRate) + " Hz");
		if (!listed(acodec->sample_fmts, AV_SAMPLE_FMT_FLTP, AV_SAMPLE_FMT_NONE))
			return fault(ErrorCode::Unsupported,
			             "the AAC encoder does not take planar float");
		audio_ = avcodec_alloc_context3(acodec);
		if (!audio_)
			return fault(ErrorCode::Internal, "out of memory");
		audio_->sample_fmt = AV_SAMPLE_FMT_FLTP;
		audio_->sample_rate = format_.audioRate;
		av_channel_layout_default(&audio_->ch_layout, format_.audioChannels);
		audio_->bit_rate = 64000 * format_.audioChannels; // speech
		audio_->time_base = AVRational{ 1, format_.audioRate };
		if (globalHeader)
			audio_->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
		if ((err = avcodec_open2(audio_, acodec, nullptr)) < 0)
			return fault(ErrorCode::Unsupported, "cannot open the AAC encoder", err);
		audioStream_ = avformat_new_stream(muxer_, nullptr);
		if (!audioStream_)
			return fault(ErrorCode::Internal, "cannot add an audio stream");
		err = avcodec_parameters_from_context(audioStream_->codecpar, audio_);
		if (err < 0)
			return fault(ErrorCode::Internal, "cannot describe the audio stream", err);
		audioStream_->time_base = audio_->time_base;

		audioFrame_ = av_frame_alloc();
		if (!audioFrame_)
			return fault(ErrorCode::Internal, "out of memory");
		audioFrame_->format = AV_SAMPLE_FMT_FLTP;
		audioFrame_->sample_rate = format_.audioRate;
		audioFrame_->nb_samples = audio_->frame_size;
		if ((err = av_channel_layout_copy(&audioFrame_->ch_layout, &audio_->ch_layout)) <
		            0 ||
		    (err = av_frame_get_buffer(audioFrame_, 0)) < 0)
			return fault(ErrorCode::Internal, "cannot allocate an audio frame", err);
		pendingAudio_.assign(static_cast<size_t>(format_.audioChannels), {});
	}

	if ((err = avio_open(&muxer_->pb, tmpPath_.c_str(), AVIO_FLAG_WRITE)) < 0)
		return fault(ErrorCode::Io, "cannot create " + tmpPath_.string(), err);
	// The index at the front, so that players can start before the end.
	AVDictionary *muxOptions = nullptr;
	av_dict_set(&muxOptions, "movflags", "+faststart", 0);
	err = avformat_write_header(muxer_, &muxOptions);
	av_dict_free(&muxOptions);
	if (err < 0)
		return fault(ErrorCode::Io, "cannot write the MP4 header", err);
	return {};
}

Status Mp4Writer::encode(AVCodecContext *codec, AVStream *stream, AVFrame *frame)
{
	int err = avcodec_send_frame(codec, frame);
	if (err < 0)
		return fault(ErrorCode::Internal,
		             std::string("encoder ") + codec->codec->name + " refused a frame",
		             err);
	for (;;) {
		err = avcodec_receive_packet(codec, packet_);
		if (err == AVERROR(EAGAIN) || err == AVERROR_EOF)
			return {};
		if (err < 0)
			return fault(ErrorCode::Internal,
			             std::string("encoder ") + codec->codec->name + " failed", err);
		av_packet_rescale_ts(packet_, codec->time_base, stream->time_base);
		packet_->stream_index = stream->index;
		// Interleaves the two streams by time; takes the packet's data.
		err = av_interleaved_write_frame(muxer_, packet_);
		if (err < 0)
			return fault(ErrorCode::Io, "cannot write to " + tmpPath_.string(), err);
	}
}

Status Mp4Writer::writeFrame(const cv::Mat &bgr)
{
	if (closed_)
		return fault(ErrorCode::InvalidArgument, "frame written after close");
	if (bgr.type() != CV_8UC3 || bgr.cols != format_.width || bgr.rows != format_.height)
		return fault(ErrorCode::InvalidArgument,
		             "frame " + std::to_string(frames_) + " is not a " +
		                     std::to_string(format_.width) + "x" +
		                     std::to_string(format_.height) + " BGR image");
	int err = av_frame_make_writable(videoFrame_);
	if (err < 0)
		return fault(ErrorCode::Internal, "cannot reuse the video frame", err);
	const uint8_t *src[1] = { bgr.data };
	const int srcStride[1] = { static_cast<int>(bgr.step[0]) };
	sws_scale(sws_, src, srcStride, 0, format_.height, videoFrame_->data,
	          videoFrame_->linesize);
	videoFrame_->pts = frames_;
	if (Status s = encode(video_, videoStream_, videoFrame_); !s)
		return s;
	++frames_;
	return {};
}

Status Mp4Writer::writeAudio(std::span<const int16_t> interleaved)
{
	if (closed_)
		return fault(ErrorCode::InvalidArgument, "audio written after close");
	if (!audio_)
		return fault(ErrorCode::InvalidArgument, "the file was opened without audio");
	const auto channels = static_cast<size_t>(format_.audioChannels);
	if (interleaved.size() % channels)
		return fault(ErrorCode::InvalidArgument,
		             std::to_string(interleaved.size()) + " samples are not whole " +
		                     std::to_string(channels) + "-channel frames");
	// S16 to planar float is a scale and a de-interleave: no resampler needed.
	const size_t frames = interleaved.size() / channels;
	for (size_t c = 0; c < channels; ++c) {
		std::vector<float> &plane = pendingAudio_[c];
		plane.reserve(plane.size() + frames);
		for (size_t f = 0; f < frames; ++f)
			plane.push_back(static_cast<float>(interleaved[f * channels + c]) /
			                32768.0f);
	}
	audioFrames_ += static_cast<int64_t>(frames);
	return encodeAudioFrames(false);
}

// Hand whole AAC frames to the encoder (and with `flush` the remainder, which
// FFmpeg lets the last frame be).
Status Mp4Writer::encodeAudioFrames(bool flush)
{
	const auto frameSize = static_cast<size_t>(audio_->frame_size);
	const size_t available = pendingAudio_[0].size();
	size_t used = 0;
	while (available - used >= frameSize || (flush && used < available)) {
		const size_t n = std::min(frameSize, available - used);
		int err = av_frame_make_writable(audioFrame_);
		if (err < 0)
			return fault(ErrorCode::Internal, "cannot reuse the audio frame", err);
		audioFrame_->nb_samples = static_cast<int>(n);
		for (size_t c = 0; c < pendingAudio_.size(); ++c)
			std::copy_n(pendingAudio_[c].begin() + static_cast<long>(used), n,
			            reinterpret_cast<float *>(audioFrame_->data[c]));
		audioFrame_->pts = audioPts_;
		if (Status s = encode(audio_, audioStream_, audioFrame_); !s)
			return s;
		audioPts_ += static_cast<int64_t>(n);
		used += n;
	}
	for (std::vector<float> &plane : pendingAudio_)
		plane.erase(plane.begin(), plane.begin() + static_cast<long>(used));
	return {};
}

Status Mp4Writer::close()
{
	if (closed_)
		return {};
	closed_ = true;
	if (frames_ == 0)
		return fault(ErrorCode::InvalidArgument, "no video frames were written");
	if (audio_) {
		if (Status s = encodeAudioFrames(true); !s)
			return s;
		if (Status s = encode(audio_, audioStream_, nullptr); !s)
			return s;
	}
	if (Status s = encode(video_, videoStream_, nullptr); !s)
		return s;
	int err = av_write_trailer(muxer_);
	if (err < 0)
		return fault(ErrorCode::Io, "cannot finish the MP4", err);
	err = avio_closep(&muxer_->pb);
	if (err < 0)
		return fault(ErrorCode::Io, "cannot close " + tmpPath_.string(), err);
	release();
	if (Status s = commitRename(tmpPath_, path_); !s)
		return s;
	tmpPath_.clear();
	TH_LOG(Mp4Writer, Info) << path_.string() << ": " << frames_ << " frames (" << videoEncoder_
	                        << ")" << (format_.audioRate ? ", audio " : "")
	                        << (format_.audioRate ? std::to_string(audioFrames_) + " samples"
	                                              : std::string());
	return {};
}

} // namespace th
