#include "capture/take_import.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <vector>

#include "capture/corpus_layout.h"
#include "capture/take_list.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/channel_layout.h>
#include <libavutil/error.h>
#include <libavutil/pixdesc.h>
#include <libswresample/swresample.h>
#include <libswscale/swscale.h>
}

#include <opencv2/core.hpp>

#include "capture/ffmpeg_util.h"
#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(TakeImport)

namespace {

// Bounds the audio held in memory (one sentence lasts seconds, not hours).
constexpr int64_t kMaxTakeSeconds = 600;
constexpr AVRational kNsBase = { 1, 1'000'000'000 };

struct FormatCloser {
	void operator()(AVFormatContext *c) const { avformat_close_input(&c); }
};
struct CodecFreer {
	void operator()(AVCodecContext *c) const { avcodec_free_context(&c); }
};
struct FrameFreer {
	void operator()(AVFrame *f) const { av_frame_free(&f); }
};
struct PacketFreer {
	void operator()(AVPacket *p) const { av_packet_free(&p); }
};
struct SwrFreer {
	void operator()(SwrContext *s) const { swr_free(&s); }
};
struct SwsFreer {
	void operator()(SwsContext *s) const { sws_freeContext(s); }
};

Result<std::unique_ptr<AVCodecContext, CodecFreer>> openDecoder(const AVStream &stream,
                                                                const std::string &where)
{
	const AVCodec *codec = avcodec_find_decoder(stream.codecpar->codec_id);
	if (!codec)
		return Error{ ErrorCode::Unsupported,
			      where + "no decoder for " +
			              avcodec_get_name(stream.codecpar->codec_id) };
	std::unique_ptr<AVCodecContext, CodecFreer> ctx(avcodec_alloc_context3(codec));
	if (!ctx)
		return Error{ ErrorCode::Internal, where + "out of memory" };
	int err = avcodec_parameters_to_context(ctx.get(), stream.codecpar);
	if (err >= 0) {
		ctx->pkt_timebase = stream.time_base;
		err = avcodec_open2(ctx.get(), codec, nullptr);
	}
	if (err < 0)
		return Error{ ErrorCode::Corrupt, where + "cannot open the " + codec->name +
			                                  " decoder: " + avErrorString(err) };
	return ctx;
}

// One import: the recording's demuxer and decoders feeding a TakeWriter.
class Importer
{
public:
	explicit Importer(const fs::path &path) : path_(path), where_(path.string() + ": ") {}

	Status open();
	// Frame size, average frame rate and audio rate of the recording.
	CorpusInfo corpusInfo() const;
	const AVStream &video() const { return *format_->streams[videoIndex_]; }
	const AVStream &audio() const { return *format_->streams[audioIndex_]; }
	bool copiesMjpeg() const { return !videoDecoder_; }

	// Reads every packet into `writer`, then lays the audio on the frames' clock.
	Status run(TakeWriter &writer, const CorpusInfo &ci, TakeImportReport &report);

private:
	// Frames over the span of their times, from a pass over the packets; 0 when unknown.
	double measureFrameRate() const;
	Status videoPacket(TakeWriter &writer, const AVPacket *packet);
	Status drainVideo(TakeWriter &writer);
	Status drainAudio();
	Status frameTime(int64_t pts, const AVRational &base, int64_t &takeNs);
	Status resample(const AVFrame *frame);
	Status writeAudio(TakeWriter &writer, const CorpusInfo &ci, TakeImportReport &report);

	fs::path path_;
	std::string where_;
	std::unique_ptr<AVFormatContext, FormatCloser> format_;
	int videoIndex_ = -1;
	int audioIndex_ = -1;
	std::unique_ptr<AVCodecContext, CodecFreer> videoDecoder_; // null: MJPEG copied
	std::unique_ptr<AVCodecContext, CodecFreer> audioDecoder_;
	std::unique_ptr<AVFrame, FrameFreer> frame_;
	std::unique_ptr<SwrContext, SwrFreer> swr_;
	std::unique_ptr<SwsContext, SwsFreer> sws_;
	cv::Mat bgr_;
	std::vector<uint8_t> jpeg_;
	int width_ = 0;
	int height_ = 0;
	double fps_ = 0;
	int outRate_ = 0;
	int outChannels_ = 0;
	int64_t maxAudioFrames_ = 0;
	// Container times (ns) of the first frame and of the first audio sample.
	bool haveFirstFrame_ = false;
	int64_t firstFrameNs_ = 0;
	int64_t lastTakeNs_ = 0;
	bool haveAudioStart_ = false;
	int64_t audioStartNs_ = 0;
	std::vector<int16_t> audioSamples_; // resampled, interleaved
	std::vector<int16_t> audioChunk_;
};

Status Importer::open()
{
	std::error_code ec;
	if (!fs::is_regular_file(path_, ec))
		return Error{ ErrorCode::NotFound, where_ + "no such file" };
	AVFormatContext *ctx = nullptr;
	int err = avformat_open_input(&ctx, path_.c_str(), nullptr, nullptr);
	if (err < 0)
		return Error{ ErrorCode::Corrupt,
			      where_ + "not a recording FFmpeg can read: " + avErrorString(err) };
	format_.reset(ctx);
	err = avformat_find_stream_info(ctx, nullptr);
	if (err < 0)
		return Error{ ErrorCode::Corrupt,
			      where_ + "cannot read its streams: " + avErrorString(err) };
	videoIndex_ = av_find_best_stream(ctx, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
	if (videoIndex_ < 0)
		return Error{ ErrorCode::Unsupported, where_ + "no video stream" };
	audioIndex_ = av_find_best_stream(ctx, AVMEDIA_TYPE_AUDIO, -1, videoIndex_, nullptr, 0);
	if (audioIndex_ < 0)
		return Error{ ErrorCode::Unsupported,
			      where_ + "no audio stream (a take needs the speech)" };

	const AVCodecParameters &vp = *video().codecpar;
	width_ = vp.width;
	height_ = vp.height;
	if (width_ < 1 || width_ > 65535 || height_ < 1 || height_ > 65535)
		return Error{ ErrorCode::Corrupt,
			      where_ + "video frame size " + std::to_string(width_) + "x" +
			              std::to_string(height_) + " is not usable" };
	// MP4 says its average rate (frames over duration); where a container does
	// not (Matroska), it is measured from the frame times, as the base rate
	// FFmpeg guesses from them is no frame rate for a camera's uneven times.
	const AVRational rate = video().avg_frame_rate;
	fps_ = rate.num > 0 && rate.den > 0 ? av_q2d(rate) : measureFrameRate();
	if (!(fps_ > 0 && fps_ <= 1000))
		return Error{ ErrorCode::Corrupt, where_ + "the video's frame rate is unknown" };
	const int sampleRate = audio().codecpar->sample_rate;
	if (sampleRate < 1 || sampleRate > 1'000'000)
		return Error{ ErrorCode::Corrupt, where_ + "audio sample rate " +
			                                  std::to_string(sampleRate) +
			                                  " is not usable" };

	// A camera's MJPEG is stored as it came; anything else is decoded.
	if (vp.codec_id != AV_CODEC_ID_MJPEG) {
		auto decoder = openDecoder(video(), where_);
		if (!decoder)
			return decoder.error();
		videoDecoder_ = std::move(*decoder);
	}
	auto decoder = openDecoder(audio(), where_);
	if (!decoder)
		return decoder.error();
	audioDecoder_ = std::move(*decoder);
	frame_.reset(av_frame_alloc());
	if (!frame_)
		return Error{ ErrorCode::Internal, where_ + "out of memory" };
	return {};
}

double Importer::measureFrameRate() const
{
	AVFormatContext *ctx = nullptr;
	if (avformat_open_input(&ctx, path_.c_str(), nullptr, nullptr) < 0)
		return 0;
	std::unique_ptr<AVFormatContext, FormatCloser> owner(ctx);
	std::unique_ptr<AVPacket, PacketFreer> packet(av_packet_alloc());
	if (!packet || avformat_find_stream_info(ctx, nullptr) < 0 ||
	    static_cast<int>(ctx->nb_streams) <= videoIndex_)
		return 0;
	int64_t count = 0, first = 0, last = 0;
	while (av_read_frame(ctx, packet.get()) >= 0) {
		if (packet->stream_index == videoIndex_ && packet->pts != AV_NOPTS_VALUE) {
			first = count == 0 ? packet->pts : std::min(first, packet->pts);
			last = count == 0 ? packet->pts : std::max(last, packet->pts);
			count++;
		}
		av_packet_unref(packet.get());
	}
	const double span = static_cast<double>(last - first) * av_q2d(video().time_base);
	return count > 1 && span > 0 ? static_cast<double>(count - 1) / span : 0;
}

CorpusInfo Importer::corpusInfo() const
{
	CorpusInfo info;
	info.width = width_;
	info.height = height_;
	info.fps = fps_;
	info.audioRate = audio().codecpar->sample_rate;
	info.audioChannels = 1;
	return info;
}

Status Importer::frameTime(int64_t pts, const AVRational &base, int64_t &takeNs)
{
	const int64_t frameNs = static_cast<int64_t>(std::llround(1e9 / fps_));
	int64_t ns = 0;
	if (pts == AV_NOPTS_VALUE)
		ns = haveFirstFrame_ ? firstFrameNs_ + lastTakeNs_ + frameNs : 0;
	else
		ns = av_rescale_q(pts, base, kNsBase);
	if (!haveFirstFrame_) {
		haveFirstFrame_ = true;
		firstFrameNs_ = ns;
	}
	takeNs = ns - firstFrameNs_;
	if (takeNs < lastTakeNs_)
		return Error{ ErrorCode::Corrupt, where_ + "a frame's presentation time (" +
			                                  std::to_string(takeNs) +
			                                  " ns) is before the previous frame's" };
	if (takeNs > kMaxTakeSeconds * 1'000'000'000)
		return Error{ ErrorCode::Unsupported, where_ + "longer than " +
			                                      std::to_string(kMaxTakeSeconds) +
			                                      " s: a take is one sentence" };
	lastTakeNs_ = takeNs;
	return {};
}

Status Importer::videoPacket(TakeWriter &writer, const AVPacket *packet)
{
	if (videoDecoder_) {
		int err = avcodec_send_packet(videoDecoder_.get(), packet);
		if (err < 0 && err != AVERROR_EOF)
			return Error{ ErrorCode::Corrupt,
				      where_ + "frame " + std::to_string(writer.frameCount()) +
				              ": cannot decode: " + avErrorString(err) };
		return drainVideo(writer);
	}
	if (!packet)
		return {};
	const int64_t pts = packet->pts != AV_NOPTS_VALUE ? packet->pts : packet->dts;
	int64_t ns = 0;
	if (Status s = frameTime(pts, video().time_base, ns); !s)
		return s;
	return writer.writeEncodedFrame({ packet->data, static_cast<size_t>(packet->size) }, ns);
}

Status Importer::drainVideo(TakeWriter &writer)
{
	AVFrame *f = frame_.get();
	while (true) {
		const int err = avcodec_receive_frame(videoDecoder_.get(), f);
		if (err == AVERROR(EAGAIN) || err == AVERROR_EOF)
			return {};
		if (err < 0)
			return Error{ ErrorCode::Corrupt,
				      where_ + "frame " + std::to_string(writer.frameCount()) +
				              ": cannot decode: " + avErrorString(err) };
		if (f->width != width_ || f->height != height_) {
			av_frame_unref(f);
			return Error{ ErrorCode::Corrupt,
				      where_ + "frame " + std::to_string(writer.frameCount()) +
				              " changes the frame size" };
		}
		int64_t ns = 0;
		Status s = frameTime(f->best_effort_timestamp, video().time_base, ns);
		bool jpegRange = false;
		const auto source =
		        static_cast<AVPixelFormat>(plainPixelFormat(f->format, jpegRange));
		if (s) {
			sws_.reset(sws_getCachedContext(sws_.release(), f->width, f->height, source,
			                                width_, height_, AV_PIX_FMT_BGR24,
			                                SWS_BICUBIC, nullptr, nullptr, nullptr));
			if (!sws_) {
				s = Error{
					ErrorCode::Unsupported,
					where_ + "cannot convert pixel format " +
					        std::string(av_get_pix_fmt_name(
					                static_cast<AVPixelFormat>(f->format)))
				};
			}
		}
		if (s) {
			// Phone video is BT.709, often full range: convert as the stream says.
			const int space =
			        f->colorspace == AVCOL_SPC_BT709 ? SWS_CS_ITU709 : SWS_CS_DEFAULT;
			const bool fullRange = f->color_range == AVCOL_RANGE_JPEG || jpegRange;
			sws_setColorspaceDetails(
			        sws_.get(), sws_getCoefficients(space), fullRange ? 1 : 0,
			        sws_getCoefficients(SWS_CS_DEFAULT), 1, 0, 1 << 16, 1 << 16);
			bgr_.create(height_, width_, CV_8UC3);
			uint8_t *dst[1] = { bgr_.data };
			const int dstStride[1] = { static_cast<int>(bgr_.step) };
			sws_scale(sws_.get(), f->data, f->linesize, 0, f->height, dst, dstStride);
			s = writer.writeFrame(bgr_, ns);
		}
		av_frame_unref(f);
		if (!s)
			return s;
	}
}

Status Importer::resample(const AVFrame *f)
{
	if (!swr_) {
		AVChannelLayout out;
		av_channel_layout_default(&out, outChannels_);
		// Channels without a layout (some containers) as the usual one for their count.
		AVChannelLayout in;
		if (f->ch_layout.order == AV_CHANNEL_ORDER_UNSPEC)
			av_channel_layout_default(&in, f->ch_layout.nb_channels);
		else
			av_channel_layout_copy(&in, &f->ch_layout);
		SwrContext *swr = nullptr;
		int err = swr_alloc_set_opts2(&swr, &out, AV_SAMPLE_FMT_S16, outRate_, &in,
		                              static_cast<AVSampleFormat>(f->format),
		                              f->sample_rate, 0, nullptr);
		av_channel_layout_uninit(&out);
		av_channel_layout_uninit(&in);
		swr_.reset(swr);
		if (err >= 0)
			err = swr_init(swr);
		if (err < 0)
			return Error{ ErrorCode::Unsupported,
				      where_ + "cannot resample its audio: " + avErrorString(err) };
	}
	const int capacity = swr_get_out_samples(swr_.get(), f ? f->nb_samples : 0);
	if (capacity <= 0)
		return {};
	audioChunk_.resize(static_cast<size_t>(capacity) * static_cast<size_t>(outChannels_));
	uint8_t *out[1] = { reinterpret_cast<uint8_t *>(audioChunk_.data()) };
	const int n = swr_convert(swr_.get(), out, capacity,
	                          f ? const_cast<const uint8_t **>(f->extended_data) : nullptr,
	                          f ? f->nb_samples : 0);
	if (n < 0)
		return Error{ ErrorCode::Corrupt,
			      where_ + "cannot resample its audio: " + avErrorString(n) };
	audioSamples_.insert(audioSamples_.end(), audioChunk_.begin(),
	                     audioChunk_.begin() + static_cast<ptrdiff_t>(n) * outChannels_);
	if (static_cast<int64_t>(audioSamples_.size()) / outChannels_ > maxAudioFrames_)
		return Error{ ErrorCode::Unsupported, where_ + "audio longer than " +
			                                      std::to_string(kMaxTakeSeconds) +
			                                      " s: a take is one sentence" };
	return {};
}

Status Importer::drainAudio()
{
	AVFrame *f = frame_.get();
	while (true) {
		const int err = avcodec_receive_frame(audioDecoder_.get(), f);
		if (err == AVERROR(EAGAIN) || err == AVERROR_EOF)
			return {};
		if (err < 0)
			return Error{ ErrorCode::Corrupt,
				      where_ + "cannot decode its audio: " + avErrorString(err) };
		if (!haveAudioStart_) {
			haveAudioStart_ = true;
			// pts is moved past the samples the decoder skips (AAC's priming);
			// the stream's start time when a frame has none.
			int64_t pts = f->pts != AV_NOPTS_VALUE ? f->pts : f->best_effort_timestamp;
			if (pts == AV_NOPTS_VALUE)
				pts = audio().start_time;
			audioStartNs_ = pts != AV_NOPTS_VALUE
			                        ? av_rescale_q(pts, audio().time_base, kNsBase)
			                        : 0;
		}
		Status s = resample(f);
		av_frame_unref(f);
		if (!s)
			return s;
	}
}

Status Importer::writeAudio(TakeWriter &writer, const CorpusInfo &ci, TakeImportReport &report)
{
	const int64_t frames = writer.frameCount();
	if (frames == 0)
		return Error{ ErrorCode::Corrupt, where_ + "no video frame decodes" };
	if (audioSamples_.empty())
		return Error{ ErrorCode::Corrupt, where_ + "no audio decodes" };
	// The take's audio lasts what its frames do at the corpus rate (what the
	// corpus check and the aligner expect), from the first frame on.
	const int64_t total =
	        static_cast<int64_t>(std::llround(static_cast<double>(frames) / ci.fps * outRate_));
	if (total > maxAudioFrames_)
		return Error{ ErrorCode::Unsupported,
			      where_ + "longer than " + std::to_string(kMaxTakeSeconds) + " s" };
	report.audioOffsetNs = audioStartNs_ - firstFrameNs_;
	const int64_t offset = static_cast<int64_t>(
	        std::llround(static_cast<double>(report.audioOffsetNs) * 1e-9 * outRate_));
	const int64_t have = static_cast<int64_t>(audioSamples_.size()) / outChannels_;
	std::vector<int16_t> out(static_cast<size_t>(total * outChannels_), 0);
	const int64_t from = std::max<int64_t>(0, offset);
	const int64_t to = std::min(total, have + offset);
	if (to > from)
		std::copy(audioSamples_.begin() + (from - offset) * outChannels_,
		          audioSamples_.begin() + (to - offset) * outChannels_,
		          out.begin() + from * outChannels_);
	if (to - from < total)
		TH_LOG(TakeImport, Info)
		        << path_.string() << ": " << total - std::max<int64_t>(0, to - from)
		        << " audio frames of silence where the recording has none";
	report.audioFrames = total;
	return writer.writeAudio(out);
}

Status Importer::run(TakeWriter &writer, const CorpusInfo &ci, TakeImportReport &report)
{
	outRate_ = ci.audioRate;
	outChannels_ = ci.audioChannels;
	maxAudioFrames_ = kMaxTakeSeconds * outRate_;
	std::unique_ptr<AVPacket, PacketFreer> packet(av_packet_alloc());
	if (!packet)
		return Error{ ErrorCode::Internal, where_ + "out of memory" };
	while (true) {
		const int err = av_read_frame(format_.get(), packet.get());
		if (err == AVERROR_EOF)
			break;
		if (err < 0)
			return Error{ ErrorCode::Corrupt,
				      where_ + "cannot read: " + avErrorString(err) };
		Status s;
		if (packet->stream_index == videoIndex_) {
			s = videoPacket(writer, packet.get());
		} else if (packet->stream_index == audioIndex_) {
			const int sent = avcodec_send_packet(audioDecoder_.get(), packet.get());
			s = sent < 0 ? Status(Error{ ErrorCode::Corrupt,
			                             where_ + "cannot decode its audio: " +
			                                     avErrorString(sent) })
			             : drainAudio();
		}
		av_packet_unref(packet.get());
		if (!s)
			return s;
	}
	// The decoders' last frames, then the resampler's.
	if (Status s = videoPacket(writer, nullptr); !s)
		return s;
	avcodec_send_packet(audioDecoder_.get(), nullptr);
	if (Status s = drainAudio(); !s)
		return s;
	if (swr_)
		if (Status s = resample(nullptr); !s)
			return s;
	report.frames = writer.frameCount();
	return writeAudio(writer, ci, report);
}

// Opens the corpus in `dir`, or makes it when `dir` is missing or empty.
Result<Corpus> openOrCreateCorpus(const fs::path &dir, const CorpusInfo &info, bool &created)
{
	std::error_code ec;
	const bool exists = fs::exists(dir, ec);
	if (exists && fs::is_directory(dir, ec) && !fs::is_empty(dir, ec)) {
		if (!fs::exists(dir / corpus_file::kCorpusJson, ec))
			return Error{ ErrorCode::InvalidArgument,
				      dir.string() +
				              ": not a corpus (no corpus.json) and not empty; "
				              "a new corpus is made only in a missing or empty "
				              "folder" };
		return Corpus::open(dir);
	}
	Result<Corpus> corpus = Corpus::create(dir, info);
	created = corpus.ok();
	return corpus;
}

// Undoes a corpus made for a take that then failed: its files only.
void removeCreatedCorpus(const fs::path &dir, bool dirExisted)
{
	std::error_code ec;
	if (!dirExisted) {
		fs::remove_all(dir, ec);
		return;
	}
	fs::remove_all(dir / corpus_file::kTakesDir, ec);
	fs::remove(dir / corpus_file::kCorpusJson, ec);
}

} // namespace

std::string nextTakeId(const Corpus &corpus)
{
	std::set<std::string> taken(corpus.info().takes.begin(), corpus.info().takes.end());
	std::error_code ec;
	for (fs::directory_iterator it(corpus.takesDir(), ec), end; !ec && it != end;
	     it.increment(ec)) {
		std::string name = it->path().filename().string();
		if (name.size() > 9 && name.front() == '.' && name.ends_with(".partial"))
			name = name.substr(1, name.size() - 9);
		taken.insert(name);
	}
	std::string prefix = "s";
	size_t width = 4;
	if (!corpus.info().takes.empty()) {
		const std::string &last = corpus.info().takes.back();
		const size_t digits = last.find_last_not_of("0123456789") + 1; // npos + 1 == 0
		if (digits < last.size() && last.size() - digits <= 9) {
			prefix = last.substr(0, digits);
			width = last.size() - digits;
		}
	}
	int64_t next = 1;
	for (const std::string &id : taken) {
		if (id.size() <= prefix.size() || id.size() - prefix.size() > 12 ||
		    id.compare(0, prefix.size(), prefix) != 0)
			continue;
		const std::string rest = id.substr(prefix.size());
		if (rest.find_first_not_of("0123456789") == std::string::npos)
			next = std::max<int64_t>(next, std::stoll(rest) + 1);
	}
	while (true) {
		std::string number = std::to_string(next);
		if (number.size() < width)
			number.insert(0, width - number.size(), '0');
		std::string id = prefix + number;
		if (!isValidTakeId(id)) // a prefix of 60 characters counted past its width
			id = "s" + number;
		if (!taken.count(id))
			return id;
		next++;
	}
}

Result<TakeImportReport> importTake(const fs::path &dir, const TakeImportOptions &options)
{
	TakeImportReport report;
	const std::string transcript = normaliseTranscript(options.transcript);
	if (transcript.empty())
		return Error{ ErrorCode::InvalidArgument,
			      options.recording.string() + ": the transcript is empty" };
	Importer importer(options.recording);
	if (Status s = importer.open(); !s)
		return s.error();
	report.sourceCodec = avcodec_get_name(importer.video().codecpar->codec_id);
	report.copiedMjpeg = importer.copiesMjpeg();
	report.sourceAudioRate = importer.audio().codecpar->sample_rate;

	std::error_code ec;
	const bool dirExisted = fs::exists(dir, ec);
	Result<Corpus> corpus =
	        openOrCreateCorpus(dir, importer.corpusInfo(), report.createdCorpus);
	if (!corpus)
		return corpus.error();
	auto failed = [&](Error e) -> Result<TakeImportReport> {
		if (report.createdCorpus)
			removeCreatedCorpus(dir, dirExisted);
		return e;
	};
	const CorpusInfo &ci = corpus->info();
	const CorpusInfo mine = importer.corpusInfo();
	if (mine.width != ci.width || mine.height != ci.height)
		return failed(Error{
		        ErrorCode::Unsupported,
		        options.recording.string() + ": frames are " + std::to_string(mine.width) +
		                "x" + std::to_string(mine.height) + ", the corpus " + dir.string() +
		                " is " + std::to_string(ci.width) + "x" +
		                std::to_string(ci.height) +
		                " (a corpus has one frame size; scale the recording)" });
	if (ci.audioRate == 0)
		return failed(Error{ ErrorCode::Unsupported,
		                     dir.string() + ": the corpus has no audio (audio_rate 0)" });

	report.id = options.id.empty() ? nextTakeId(*corpus) : options.id;
	const auto &takes = ci.takes;
	if (std::find(takes.begin(), takes.end(), report.id) != takes.end())
		return failed(Error{ ErrorCode::InvalidArgument,
		                     dir.string() + ": take \"" + report.id + "\" exists" });
	TakeInfo info;
	info.id = report.id;
	info.transcript = transcript;
	info.source = "file:" + fs::absolute(options.recording, ec).string();
	auto writer = TakeWriter::begin(*corpus, info);
	if (!writer)
		return failed(writer.error());
	(*writer)->setJpegQuality(options.jpegQuality);
	if (Status s = importer.run(**writer, ci, report); !s) {
		(*writer)->abandon();
		return failed(s.error());
	}
	const fs::path partial = (*writer)->partialDir();
	if (Status s = (*writer)->commit(); !s) {
		// Renamed into place but not registered: the folder is ours to remove.
		if (!fs::exists(partial, ec))
			fs::remove_all(corpus->takeDir(report.id), ec);
		(*writer)->abandon();
		return failed(s.error());
	}
	TH_LOG(TakeImport, Info) << options.recording.string() << ": take \"" << report.id
	                         << "\" in " << dir.string();
	return report;
}

} // namespace th
