#include "synth/speech/forced_aligner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

extern "C" {
#include <libavutil/channel_layout.h>
#include <libavutil/opt.h>
#include <libswresample/swresample.h>
}
#include <pocketsphinx.h>
#include <sphinxbase/jsgf.h>

#include "platform/log.h"
#include "synth/speech/espeak_tts.h"
#include "synth/speech/pocketsphinx_decoder.h"
#include "synth/speech/text_words.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(ForcedAligner)

namespace {

constexpr int kDecoderRate = 16000; // the en-us model's sample rate
constexpr int kFrameRate = 100;     // the model's frames per second (-frate)
constexpr int64_t kHtkPerFrame = kHtkUnitsPerSecond / kFrameRate;
constexpr double kMinSeconds = 0.1;
constexpr const char *kSearchName = "align";
constexpr const char *kSilWord = "sil";

std::string phoneWord(Phone phone)
{
	return phone == Phone::Sil ? std::string(kSilWord) : "p_" + std::string(phoneName(phone));
}

std::string upper(std::string_view s)
{
	std::string out(s);
	for (char &c : out)
		c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
	return out;
}

// Does the phone sequence spell the words in order, each by one of its
// pronunciations? The decoder's best path may miss the grammar's final state
// and then returns whatever it reached; this catches that.
bool followsGrammar(std::span<const Phone> phones, std::span<const WordPronunciations> words)
{
	std::set<size_t> reach{ 0 };
	for (const WordPronunciations &w : words) {
		std::set<size_t> next;
		for (size_t at : reach)
			for (const Pronunciation &p : w.alternatives)
				if (at + p.size() <= phones.size() &&
				    std::equal(p.begin(), p.end(),
				               phones.begin() + static_cast<long>(at)))
					next.insert(at + p.size());
		reach = std::move(next);
		if (reach.empty())
			return false;
	}
	return reach.count(phones.size()) > 0;
}

// ps_set_jsgf_string() as it should be: 5prealpha's never frees the parsed
// grammar (a leak per call, which LeakSanitizer reports), so parse and build
// the FSG here with sphinxbase's JSGF API and free both.
bool setGrammar(ps_decoder_t *ps, const std::string &grammar)
{
	jsgf_t *jsgf = jsgf_parse_string(grammar.c_str(), nullptr);
	if (!jsgf)
		return false;
	bool ok = false;
	if (jsgf_rule_t *rule = jsgf_get_public_rule(jsgf)) {
		const float lw = cmd_ln_float32_r(ps_get_config(ps), "-lw");
		if (fsg_model_t *fsg = jsgf_build_fsg(jsgf, rule, ps_get_logmath(ps), lw)) {
			ok = ps_set_fsg(ps, kSearchName, fsg) >= 0;
			fsg_model_free(fsg); // the search keeps its own reference
		}
	}
	jsgf_grammar_free(jsgf);
	return ok;
}

std::string formatBeam(double beam)
{
	char text[32];
	std::snprintf(text, sizeof(text), "%g", beam);
	return text;
}

// A phone (or pause) of the decoder's best path and its first 10 ms frame.
struct Segment {
	Phone phone;
	int startFrame;
};

// Decodes `audio` (16 kHz mono) through `grammar`; the segments of the best
// path, empty or partial when the path does not reach the grammar's end.
Result<std::vector<Segment>> decodeSegments(ps_decoder_t *ps, const std::string &grammar,
                                            std::span<const int16_t> audio)
{
	if (!setGrammar(ps, grammar) || ps_set_search(ps, kSearchName) < 0)
		return Error(ErrorCode::Internal, "pocketsphinx rejected the alignment grammar");
	if (ps_start_utt(ps) < 0 ||
	    ps_process_raw(ps, audio.data(), audio.size(), FALSE, TRUE) < 0 || ps_end_utt(ps) < 0)
		return Error(ErrorCode::Internal, "pocketsphinx failed to decode the audio");
	std::vector<Segment> segments;
	for (ps_seg_t *seg = ps_seg_iter(ps); seg; seg = ps_seg_next(seg)) {
		const std::string_view word = ps_seg_word(seg);
		int sf = 0, ef = 0;
		ps_seg_frames(seg, &sf, &ef);
		Phone phone = Phone::Sil;
		if (word.starts_with("p_")) {
			Result<Phone> p = phoneFromName(word.substr(2));
			if (!p) {
				// The word belongs to the iterator: copy it before freeing.
				Error error(ErrorCode::Internal,
				            "pocketsphinx returned an unknown word '" +
				                    std::string(word) + "'");
				ps_seg_free(seg);
				return error;
			}
			phone = *p;
		} else if (word != kSilWord && word != "<sil>" && word != "<s>" && word != "</s>") {
			continue; // "(NULL)": a transition without frames
		}
		if (ef < sf)
			continue;
		segments.push_back({ phone, sf });
	}
	return segments;
}

} // namespace

// One pocketsphinx decoder with the phone-word dictionary loaded.
class ForcedAligner::Decoder
{
public:
	static Result<std::unique_ptr<Decoder>> create(const ForcedAlignerOptions &options);
	~Decoder()
	{
		if (ps_)
			ps_free(ps_);
	}
	Decoder(const Decoder &) = delete;
	Decoder &operator=(const Decoder &) = delete;

	ps_decoder_t *get() const { return ps_; }

private:
	explicit Decoder(ps_decoder_t *ps) : ps_(ps) {}
	ps_decoder_t *ps_;
};

Result<std::unique_ptr<ForcedAligner::Decoder>>
ForcedAligner::Decoder::create(const ForcedAlignerOptions &options)
{
	routePocketsphinxLog();
	std::vector<std::string> args = {
		"-hmm",
		options.modelDir.string(),
		"-beam",
		formatBeam(options.beam),
		"-pbeam",
		formatBeam(options.pbeam),
		"-wbeam",
		formatBeam(options.wbeam),
		"-frate",
		std::to_string(kFrameRate),
		"-samprate",
		std::to_string(kDecoderRate),
		// Silence is in the grammar; voice activity detection would cut it.
		"-remove_silence",
		"no",
		// The front end's noise subtraction keeps its noise estimate from
		// one utterance to the next, so a reused decoder aligned the same
		// take differently the second time (and results depended on which
		// takes a worker had seen). Without it alignment is deterministic,
		// and on fixture sentences 101-160 no worse (16.9 ms mean, was 17.3).
		"-remove_noise",
		"no",
		"-cmn",
		"batch",
		// Filler words (noise, breath) would let the path skip phones' frames.
		"-fsgusefiller",
		"no",
	};
	Result<ps_decoder_s *> made = makeDecoder(std::move(args), options.modelDir.string());
	if (!made)
		return made.error();
	ps_decoder_t *ps = *made;
	std::unique_ptr<Decoder> decoder(new Decoder(ps));
	// The dictionary has one word per phone; the grammar spells words with them.
	for (Phone phone : allPhones()) {
		const std::string word = phoneWord(phone);
		const std::string phones = phone == Phone::Sil ? "SIL" : upper(phoneName(phone));
		if (ps_add_word(ps, word.c_str(), phones.c_str(), FALSE) < 0)
			return Error(ErrorCode::Corrupt,
			             options.modelDir.string() +
			                     ": the acoustic model has no phone " + phones);
	}
	return decoder;
}

ForcedAligner::ForcedAligner(const ForcedAlignerOptions &options, CmuDict dict,
                             std::unique_ptr<EspeakTts> tts)
        : options_(options), dict_(std::move(dict)), tts_(std::move(tts))
{}

ForcedAligner::~ForcedAligner() = default;

Result<std::unique_ptr<ForcedAligner>> ForcedAligner::create(const ForcedAlignerOptions &options)
{
	for (double beam : { options.beam, options.pbeam, options.wbeam })
		if (!(beam > 0 && beam < 1))
			return Error(ErrorCode::InvalidArgument,
			             "aligner beams must lie in (0, 1), not " + formatBeam(beam));
	if (!std::isfinite(options.boundaryShiftMs) || std::abs(options.boundaryShiftMs) > 100)
		return Error(ErrorCode::InvalidArgument,
		             "aligner boundary shift must lie within +-100 ms");
	if (!(options.pausePenaltyNats >= 0.0 && options.pausePenaltyNats <= 100.0))
		return Error(ErrorCode::InvalidArgument,
		             "aligner pause penalty must lie in [0, 100] nats");
	if (Status s = checkAcousticModel(options.modelDir); !s)
		return s.error();
	Result<CmuDict> dict = CmuDict::read(options.dictionary);
	if (!dict)
		return dict.error();
	Result<std::unique_ptr<EspeakTts>> tts = EspeakTts::create(options.espeakVoice);
	if (!tts)
		return tts.error();
	return std::unique_ptr<ForcedAligner>(
	        new ForcedAligner(options, std::move(*dict), std::move(*tts)));
}

Result<std::vector<WordPronunciations>> ForcedAligner::pronunciations(const std::string &transcript)
{
	const std::vector<std::string> words = textWords(transcript);
	if (words.empty())
		return Error(ErrorCode::InvalidArgument,
		             "transcript '" + transcript + "' has no words to align");
	std::vector<WordPronunciations> out;
	for (const std::string &word : words) {
		WordPronunciations w{ word, {} };
		for (const Pronunciation &p : dict_.find(word))
			if (std::find(w.alternatives.begin(), w.alternatives.end(), p) ==
			    w.alternatives.end())
				w.alternatives.push_back(p);
		if (w.alternatives.empty() || options_.espeakAlternatives) {
			Result<std::vector<Phone>> spoken = tts_->pronounce(word);
			if (spoken && !spoken->empty() &&
			    std::find(w.alternatives.begin(), w.alternatives.end(), *spoken) ==
			            w.alternatives.end())
				w.alternatives.push_back(std::move(*spoken));
		}
		if (w.alternatives.empty())
			return Error(ErrorCode::InvalidArgument,
			             "transcript word '" + word +
			                     "' is neither in the dictionary nor pronounceable by "
			                     "espeak-ng");
		out.push_back(std::move(w));
	}
	return out;
}

std::string alignmentGrammar(std::span<const WordPronunciations> words, double pausePenaltyNats)
{
	// JSGF's "[ sil ]" is an alternative of weight 1 against a null branch of
	// weight 1: a pause costs the path nothing. sphinxbase turns a weight w
	// into a transition log-probability ln(w), not normalised and not scaled
	// by the language weight, so "/exp(-c)/ sil | /1/ <NULL>" costs c nats.
	std::string pause = " [ sil ]";
	if (pausePenaltyNats > 0.0) {
		char weighted[96];
		std::snprintf(weighted, sizeof(weighted), " ( /%.6g/ sil | /1/ <NULL> )",
		              std::exp(-pausePenaltyNats));
		pause = weighted;
	}
	std::string g = "#JSGF V1.0;\ngrammar align;\npublic <utterance> = [ sil ]";
	for (size_t i = 0; i < words.size(); ++i) {
		const WordPronunciations &w = words[i];
		g += " (";
		for (size_t a = 0; a < w.alternatives.size(); ++a) {
			if (a > 0)
				g += " |";
			for (Phone phone : w.alternatives[a])
				g += " " + phoneWord(phone);
		}
		g += " )";
		g += i + 1 == words.size() ? " [ sil ]" : pause;
	}
	g += " ;\n";
	return g;
}

Result<std::vector<int16_t>> resampleToMono(std::span<const int16_t> samples, int sampleRate,
                                            int channels, int outRate)
{
	if (sampleRate <= 0 || outRate <= 0 || sampleRate > 1'000'000 || outRate > 1'000'000)
		return Error(ErrorCode::InvalidArgument,
		             "cannot resample from " + std::to_string(sampleRate) + " Hz to " +
		                     std::to_string(outRate) + " Hz");
	if (channels <= 0 || channels > 64 || samples.size() % static_cast<size_t>(channels) != 0)
		return Error(ErrorCode::InvalidArgument,
		             "audio of " + std::to_string(samples.size()) +
		                     " samples does not hold " + std::to_string(channels) +
		                     "-channel frames");
	const size_t frames = samples.size() / static_cast<size_t>(channels);
	std::vector<int16_t> mono(frames);
	for (size_t f = 0; f < frames; ++f) {
		int sum = 0;
		for (int c = 0; c < channels; ++c)
			sum += samples[f * static_cast<size_t>(channels) + static_cast<size_t>(c)];
		mono[f] = static_cast<int16_t>(sum / channels);
	}
	if (sampleRate == outRate || mono.empty())
		return mono;

	AVChannelLayout layout;
	av_channel_layout_default(&layout, 1);
	SwrContext *swr = nullptr;
	if (swr_alloc_set_opts2(&swr, &layout, AV_SAMPLE_FMT_S16, outRate, &layout,
	                        AV_SAMPLE_FMT_S16, sampleRate, 0, nullptr) < 0 ||
	    swr_init(swr) < 0) {
		swr_free(&swr);
		return Error(ErrorCode::Internal, "libswresample cannot convert " +
		                                          std::to_string(sampleRate) + " Hz to " +
		                                          std::to_string(outRate) + " Hz");
	}
	const int64_t expected =
	        av_rescale_rnd(static_cast<int64_t>(frames), outRate, sampleRate, AV_ROUND_UP);
	std::vector<int16_t> out(static_cast<size_t>(expected) + 256);
	const uint8_t *in = reinterpret_cast<const uint8_t *>(mono.data());
	uint8_t *dst = reinterpret_cast<uint8_t *>(out.data());
	int got =
	        swr_convert(swr, &dst, static_cast<int>(out.size()), &in, static_cast<int>(frames));
	int total = got;
	// Drain what the filter still holds (the end of the clip).
	while (got > 0 && static_cast<size_t>(total) < out.size()) {
		dst = reinterpret_cast<uint8_t *>(out.data() + total);
		got = swr_convert(swr, &dst, static_cast<int>(out.size()) - total, nullptr, 0);
		if (got > 0)
			total += got;
	}
	swr_free(&swr);
	if (got < 0 || total <= 0)
		return Error(ErrorCode::Internal, "libswresample failed to resample the audio");
	out.resize(std::min<size_t>(static_cast<size_t>(total), static_cast<size_t>(expected)));
	return out;
}

Result<std::unique_ptr<ForcedAligner::Decoder>> ForcedAligner::takeDecoder()
{
	{
		std::lock_guard lock(poolMutex_);
		if (!pool_.empty()) {
			std::unique_ptr<Decoder> d = std::move(pool_.back());
			pool_.pop_back();
			return d;
		}
	}
	return Decoder::create(options_);
}

void ForcedAligner::returnDecoder(std::unique_ptr<Decoder> decoder)
{
	std::lock_guard lock(poolMutex_);
	pool_.push_back(std::move(decoder));
}

Result<std::vector<Label>> ForcedAligner::align(const AudioClip &clip,
                                                const std::string &transcript)
{
	return align(clip.samples, clip.sampleRate, clip.channels, transcript);
}

Result<std::vector<Label>> ForcedAligner::align(std::span<const int16_t> samples, int sampleRate,
                                                int channels, const std::string &transcript)
{
	if (sampleRate <= 0 || channels <= 0)
		return Error(ErrorCode::InvalidArgument,
		             "audio has no sample rate or channel count to align");
	const int64_t inFrames = static_cast<int64_t>(samples.size()) / channels;
	if (static_cast<double>(inFrames) < kMinSeconds * sampleRate)
		return Error(ErrorCode::InvalidArgument,
		             inFrames == 0
		                     ? std::string("no audio to align")
		                     : "audio of " + std::to_string(inFrames) +
		                               " samples is too short to align (under 0.1 s)");
	Result<std::vector<WordPronunciations>> words = pronunciations(transcript);
	if (!words)
		return words.error();
	Result<std::vector<int16_t>> audio =
	        resampleToMono(samples, sampleRate, channels, kDecoderRate);
	if (!audio)
		return audio.error();

	Result<std::unique_ptr<Decoder>> decoder = takeDecoder();
	if (!decoder)
		return decoder.error();
	ps_decoder_t *ps = (*decoder)->get();

	std::vector<Segment> segments;
	std::vector<Phone> spoken;
	// A costly pause can lose the only path through the grammar (the beam
	// prunes it while it pays; 1 take of 200 on the fixture corpus): then the
	// take is decoded again with pauses free, as the aligner did before.
	std::vector<double> penalties = { options_.pausePenaltyNats };
	if (options_.pausePenaltyNats > 0.0)
		penalties.push_back(0.0);
	for (double penalty : penalties) {
		Result<std::vector<Segment>> decoded =
		        decodeSegments(ps, alignmentGrammar(*words, penalty), *audio);
		// A decoder that failed mid-utterance is not trusted again.
		if (!decoded)
			return decoded.error();
		segments = std::move(*decoded);
		spoken.clear();
		for (const Segment &s : segments)
			if (s.phone != Phone::Sil)
				spoken.push_back(s.phone);
		if (followsGrammar(spoken, *words))
			break;
		TH_LOG(ForcedAligner, Debug)
		        << "no path through the grammar with pauses at " << penalty << " nats";
	}
	returnDecoder(std::move(*decoder));
	if (!followsGrammar(spoken, *words)) {
		std::string text;
		for (const WordPronunciations &w : *words)
			text += (text.empty() ? "" : " ") + w.word;
		return Error(
		        ErrorCode::Internal,
		        "alignment failed: the decoder found no path through the transcript '" +
		                text + "' (" + std::to_string(spoken.size()) + " phones decoded)");
	}

	// Contiguous labels: runs of silence become one, the first label starts at
	// 0 and the last ends with the audio; inner boundaries move by the shift.
	const int64_t end = (inFrames * kHtkUnitsPerSecond + sampleRate - 1) / sampleRate;
	const auto shift = static_cast<int64_t>(std::llround(options_.boundaryShiftMs * 1e4));
	std::vector<Label> labels;
	for (const Segment &s : segments) {
		const std::string name(phoneName(s.phone));
		if (!labels.empty() && s.phone == Phone::Sil && labels.back().name == name)
			continue;
		int64_t start = 0;
		if (!labels.empty()) {
			// Keep every label at least one HTK unit long and inside the
			// audio: a shift past the end puts the boundary halfway.
			const int64_t previous = labels.back().start;
			start = std::max(s.startFrame * kHtkPerFrame + shift, previous + 1);
			if (start >= end)
				start = previous + (end - previous) / 2;
			if (start <= previous)
				return Error(ErrorCode::Internal,
				             "alignment put a phone after the end of the audio");
			labels.back().end = start;
		}
		labels.push_back({ start, end, name });
	}
	if (labels.empty() || labels.back().start >= end)
		return Error(ErrorCode::Internal, "alignment produced no usable labels");
	TH_LOG(ForcedAligner, Debug) << "aligned " << spoken.size() << " phones in "
	                             << static_cast<double>(inFrames) / sampleRate << " s";
	return labels;
}

} // namespace th
