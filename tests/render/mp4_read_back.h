#pragma once

// What libavformat and libavcodec make of an MP4 the project wrote: its streams,
// every decoded frame as BGR and the sound as decoded (AAC's planar float), for
// the tests of the MP4 writer and of the live sinks.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libswscale/swscale.h>
}

namespace th::test {

struct ReadBack {
	bool opened = false;
	AVCodecID videoCodec = AV_CODEC_ID_NONE;
	AVCodecID audioCodec = AV_CODEC_ID_NONE;
	int width = 0, height = 0, sampleRate = 0, channels = 0;
	double videoSeconds = 0, audioSeconds = 0;
	int frames = 0;
	int64_t samples = 0;
	std::vector<cv::Mat> images; // decoded frames as BGR
	double audioPeak = 0;
	std::vector<float> audio; // the first channel's samples, as decoded
	double audioStart = 0;    // seconds: the first decoded sample's time stamp
};

inline ReadBack readBack(const std::filesystem::path &path)
{
	ReadBack r;
	AVFormatContext *fmt = nullptr;
	if (avformat_open_input(&fmt, path.c_str(), nullptr, nullptr) < 0)
		return r;
	r.opened = avformat_find_stream_info(fmt, nullptr) >= 0;
	AVCodecContext *dec[2] = { nullptr, nullptr };
	double audioTimeBase = 0;
	int index[2] = { -1, -1 }; // video, audio
	for (unsigned i = 0; i < fmt->nb_streams; ++i) {
		const AVCodecParameters *par = fmt->streams[i]->codecpar;
		const int slot = par->codec_type == AVMEDIA_TYPE_VIDEO   ? 0
		                 : par->codec_type == AVMEDIA_TYPE_AUDIO ? 1
		                                                         : -1;
		if (slot < 0 || index[slot] >= 0)
			continue;
		index[slot] = static_cast<int>(i);
		const AVCodec *codec = avcodec_find_decoder(par->codec_id);
		dec[slot] = avcodec_alloc_context3(codec);
		avcodec_parameters_to_context(dec[slot], par);
		avcodec_open2(dec[slot], codec, nullptr);
		const AVStream *st = fmt->streams[i];
		const double seconds =
		        st->duration > 0 ? static_cast<double>(st->duration) * av_q2d(st->time_base)
		                         : 0.0;
		if (slot == 0) {
			r.videoCodec = par->codec_id;
			r.width = par->width;
			r.height = par->height;
			r.videoSeconds = seconds;
		} else {
			r.audioCodec = par->codec_id;
			r.sampleRate = par->sample_rate;
			r.channels = par->ch_layout.nb_channels;
			r.audioSeconds = seconds;
			audioTimeBase = av_q2d(st->time_base);
		}
	}
	AVPacket *pkt = av_packet_alloc();
	AVFrame *frame = av_frame_alloc();
	auto drain = [&](int slot) {
		while (avcodec_receive_frame(dec[slot], frame) >= 0) {
			if (slot == 0) {
				++r.frames;
				cv::Mat bgr(frame->height, frame->width, CV_8UC3);
				SwsContext *sws = sws_getContext(
				        frame->width, frame->height,
				        static_cast<AVPixelFormat>(frame->format), frame->width,
				        frame->height, AV_PIX_FMT_BGR24, SWS_BICUBIC, nullptr,
				        nullptr, nullptr);
				uint8_t *dst[1] = { bgr.data };
				int stride[1] = { static_cast<int>(bgr.step[0]) };
				sws_scale(sws, frame->data, frame->linesize, 0, frame->height, dst,
				          stride);
				sws_freeContext(sws);
				r.images.push_back(bgr);
			} else {
				if (r.samples == 0)
					r.audioStart =
					        static_cast<double>(frame->best_effort_timestamp) *
					        audioTimeBase;
				r.samples += frame->nb_samples;
				const auto *plane = reinterpret_cast<const float *>(frame->data[0]);
				r.audio.insert(r.audio.end(), plane, plane + frame->nb_samples);
				for (int i = 0; i < frame->nb_samples; ++i)
					r.audioPeak =
					        std::max(r.audioPeak,
					                 std::abs(static_cast<double>(plane[i])));
			}
		}
	};
	while (av_read_frame(fmt, pkt) >= 0) {
		for (int slot = 0; slot < 2; ++slot)
			if (pkt->stream_index == index[slot] && dec[slot]) {
				avcodec_send_packet(dec[slot], pkt);
				drain(slot);
			}
		av_packet_unref(pkt);
	}
	for (int slot = 0; slot < 2; ++slot)
		if (dec[slot]) {
			avcodec_send_packet(dec[slot], nullptr);
			drain(slot);
			avcodec_free_context(&dec[slot]);
		}
	av_frame_free(&frame);
	av_packet_free(&pkt);
	avformat_close_input(&fmt);
	return r;
}

} // namespace th::test
