#include "synth/speech/phone_recognizer.h"

#include <algorithm>
#include <cctype>
#include <string>

extern "C" {
#include <libavutil/channel_layout.h>
#include <libswresample/swresample.h>
}
#include <pocketsphinx.h>

#include "platform/log.h"
#include "synth/speech/phone_set.h"
#include "synth/speech/pocketsphinx_decoder.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(PhoneRecognizer)

namespace {

constexpr int kDecoderRate = 16000; // the en-us model's sample rate
constexpr int kFrameRate = 100;     // its frames per second
constexpr int64_t kHtkPerFrame = kHtkUnitsPerSecond / kFrameRate;

std::string formatFloat(double v)
{
	char buf[32];
	std::snprintf(buf, sizeof buf, "%g", v);
	return buf;
}

// A phone the decoder names ("AH", "SIL", "+NSN+") in the project's set: its
// noise and filler models are silence to a talking face.
std::string phoneOf(std::string_view decoded)
{
	if (decoded.empty() || decoded.front() == '+')
		return "sil";
	std::string lower(decoded);
	for (char &c : lower)
		c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
	return phoneFromName(lower) ? lower : "sil";
}

} // namespace

struct PhoneRecognizer::Impl {
	~Impl()
	{
		swr_free(&swr);
		if (!ps)
			return;
		if (started)
			ps_end_utt(ps);
		// 5prealpha's allphone search never frees its last backtrace (the
		// segment list) at ps_free; the backtrace of an empty utterance frees
		// it and leaves nothing.
		if (ps_start_utt(ps) >= 0) {
			if (ps_seg_t *seg = ps_seg_iter(ps))
				ps_seg_free(seg);
			ps_end_utt(ps);
		}
		ps_free(ps);
	}

	ps_decoder_t *ps = nullptr;
	SwrContext *swr = nullptr; // null when the audio is at 16 kHz already
	int rate = 0;
	int channels = 0;
	bool started = false;
	int64_t fedFrames = 0; // input sample frames since start()
	std::vector<int16_t> mono, resampled;
};

PhoneRecognizer::PhoneRecognizer(std::unique_ptr<Impl> impl) : impl_(std::move(impl))
{}

PhoneRecognizer::~PhoneRecognizer() = default;

Result<std::unique_ptr<PhoneRecognizer>>
PhoneRecognizer::create(const PhoneRecognizerOptions &options)
{
	if (Status s = checkAcousticModel(options.modelDir); !s)
		return s.error();
	std::error_code ec;
	if (!fs::is_regular_file(options.phoneLm, ec))
		return Error(ErrorCode::NotFound,
		             options.phoneLm.string() + ": no phone language model there");
	for (double beam : { options.beam, options.pbeam })
		if (!(beam > 0 && beam < 1))
			return Error(ErrorCode::InvalidArgument,
			             "recogniser beams must lie in (0, 1), not " +
			                     formatFloat(beam));
	std::vector<std::string> args = {
		"-hmm",
		options.modelDir.string(),
		"-allphone",
		options.phoneLm.string(),
		"-beam",
		formatFloat(options.beam),
		"-pbeam",
		formatFloat(options.pbeam),
		"-lw",
		formatFloat(options.languageWeight),
		"-allphone_ci",
		options.contextIndependent ? "yes" : "no",
		"-samprate",
		std::to_string(kDecoderRate),
		"-frate",
		std::to_string(kFrameRate),
		// Streaming: the cepstral mean is estimated as the audio comes, not
		// over a whole utterance; no voice activity detection, which would cut
		// the pauses the avatar must show.
		"-cmn",
		"live",
		"-remove_silence",
		"no",
		// The noise estimate would carry from one utterance to the next.
		"-remove_noise",
		"no",
	};
	Result<ps_decoder_s *> made = makeDecoder(
	        std::move(args), options.modelDir.string() + " with " + options.phoneLm.string());
	if (!made)
		return made.error();
	auto impl = std::make_unique<Impl>();
	impl->ps = *made;
	return std::unique_ptr<PhoneRecognizer>(new PhoneRecognizer(std::move(impl)));
}

Status PhoneRecognizer::start(int sampleRate, int channels)
{
	Impl &p = *impl_;
	if (sampleRate < 8000 || sampleRate > 384000 || channels < 1 || channels > 64)
		return Error(ErrorCode::InvalidArgument,
		             "cannot recognise audio of " + std::to_string(sampleRate) +
		                     " Hz and " + std::to_string(channels) + " channels");
	if (p.started)
		ps_end_utt(p.ps);
	swr_free(&p.swr);
	if (sampleRate != kDecoderRate) {
		AVChannelLayout layout;
		av_channel_layout_default(&layout, 1);
		if (swr_alloc_set_opts2(&p.swr, &layout, AV_SAMPLE_FMT_S16, kDecoderRate, &layout,
		                        AV_SAMPLE_FMT_S16, sampleRate, 0, nullptr) < 0 ||
		    swr_init(p.swr) < 0) {
			swr_free(&p.swr);
			return Error(ErrorCode::Internal,
			             "libswresample cannot convert " + std::to_string(sampleRate) +
			                     " Hz to " + std::to_string(kDecoderRate) + " Hz");
		}
	}
	p.rate = sampleRate;
	p.channels = channels;
	p.fedFrames = 0;
	if (ps_start_utt(p.ps) < 0)
		return Error(ErrorCode::Internal, "pocketsphinx cannot start an utterance");
	p.started = true;
	return {};
}

Status PhoneRecognizer::feed(std::span<const int16_t> samples)
{
	Impl &p = *impl_;
	if (!p.started)
		return Error(ErrorCode::InvalidArgument, "phone recogniser: feed() before start()");
	const size_t ch = static_cast<size_t>(p.channels);
	if (samples.size() % ch != 0)
		return Error(ErrorCode::InvalidArgument,
		             "phone recogniser: " + std::to_string(samples.size()) +
		                     " samples are not whole " + std::to_string(ch) +
		                     "-channel frames");
	const size_t frames = samples.size() / ch;
	if (frames == 0)
		return {};
	p.mono.resize(frames);
	for (size_t f = 0; f < frames; ++f) {
		int sum = 0;
		for (size_t c = 0; c < ch; ++c)
			sum += samples[f * ch + c];
		p.mono[f] = static_cast<int16_t>(sum / p.channels);
	}
	p.fedFrames += static_cast<int64_t>(frames);
	const int16_t *data = p.mono.data();
	size_t n = frames;
	if (p.swr) {
		p.resampled.resize(
		        static_cast<size_t>(swr_get_out_samples(p.swr, static_cast<int>(frames))) +
		        16);
		const uint8_t *in = reinterpret_cast<const uint8_t *>(p.mono.data());
		uint8_t *out = reinterpret_cast<uint8_t *>(p.resampled.data());
		const int got = swr_convert(p.swr, &out, static_cast<int>(p.resampled.size()), &in,
		                            static_cast<int>(frames));
		if (got < 0)
			return Error(ErrorCode::Internal,
			             "libswresample failed to resample the audio");
		data = p.resampled.data();
		n = static_cast<size_t>(got);
	}
	if (n > 0 && ps_process_raw(p.ps, data, n, FALSE, FALSE) < 0)
		return Error(ErrorCode::Internal, "pocketsphinx failed on the audio");
	return {};
}

std::vector<Label> PhoneRecognizer::hypothesis()
{
	std::vector<Label> out;
	Impl &p = *impl_;
	if (!p.started)
		return out;
	// The decoder counts frames from its first utterance on: this one's
	// begin at its first segment.
	int first = -1;
	for (ps_seg_t *seg = ps_seg_iter(p.ps); seg; seg = ps_seg_next(seg)) {
		int sf = 0, ef = 0;
		ps_seg_frames(seg, &sf, &ef);
		if (first < 0)
			first = sf;
		sf -= first;
		ef -= first;
		const std::string phone = phoneOf(ps_seg_word(seg));
		// Contiguous: each phone starts where the one before ended.
		const int64_t start = out.empty() ? 0 : out.back().end;
		const int64_t end =
		        std::max<int64_t>(start + kHtkPerFrame, int64_t{ ef + 1 } * kHtkPerFrame);
		if (!out.empty() && out.back().name == phone)
			out.back().end = end;
		else
			out.push_back(Label{ start, end, phone });
	}
	return out;
}

Result<std::vector<Label>> PhoneRecognizer::finish()
{
	Impl &p = *impl_;
	if (!p.started)
		return Error(ErrorCode::InvalidArgument,
		             "phone recogniser: finish() before start()");
	if (p.swr) {
		// What the resampler's filter still holds: the clip's last samples.
		p.resampled.resize(256);
		uint8_t *out = reinterpret_cast<uint8_t *>(p.resampled.data());
		const int got =
		        swr_convert(p.swr, &out, static_cast<int>(p.resampled.size()), nullptr, 0);
		if (got > 0)
			ps_process_raw(p.ps, p.resampled.data(), static_cast<size_t>(got), FALSE,
			               FALSE);
	}
	if (ps_end_utt(p.ps) < 0)
		return Error(ErrorCode::Internal, "pocketsphinx cannot end the utterance");
	std::vector<Label> labels = hypothesis();
	p.started = false;
	// The decoder's last frames stop short of the audio's end (its feature
	// window): the last phone holds to the end, as a label file's would.
	const int64_t end = (p.fedFrames * kHtkUnitsPerSecond + p.rate - 1) / p.rate; // rounded up
	if (labels.empty())
		labels.push_back(Label{ 0, std::max<int64_t>(end, 1), "sil" });
	else if (labels.back().end < end)
		labels.back().end = end;
	return labels;
}

double PhoneRecognizer::seconds() const
{
	return impl_->rate > 0 ? static_cast<double>(impl_->fedFrames) / impl_->rate : 0;
}

Result<std::vector<Label>> recognisePhones(PhoneRecognizer &recognizer,
                                           std::span<const int16_t> samples, int sampleRate,
                                           int channels)
{
	if (Status s = recognizer.start(sampleRate, channels); !s)
		return s.error();
	if (Status s = recognizer.feed(samples); !s)
		return s.error();
	return recognizer.finish();
}

} // namespace th
