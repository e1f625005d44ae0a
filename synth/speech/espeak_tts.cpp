#include "synth/speech/espeak_tts.h"

#include <algorithm>
#include <cstring>
#include <mutex>

#include <espeak-ng/speak_lib.h>

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(EspeakTts)

#if defined(__SANITIZE_ADDRESS__)
// espeak-ng 1.51 loses one block of its own (1.3 KB, once, when voices are
// switched); LeakSanitizer must not fail every program that speaks for it.
extern "C" const char *__lsan_default_suppressions();
extern "C" const char *__lsan_default_suppressions()
{
	return "leak:libespeak-ng.so\n";
}
#endif

namespace {

// Any voice of another language than the ones we speak, to force espeak-ng to
// build its translator again (see speak()).
constexpr const char *kResetVoice = "de";

// What one synthesis collects; the engine lock is held while it is filled.
struct Collector {
	std::vector<int16_t> audio;
	std::vector<EspeakPhoneme> phonemes;
	bool pendingWordStart = false;
	bool outOfOrder = false;
};

// espeak-ng's process-global state, shared by every EspeakTts. It is started
// once and never terminated: espeak-ng 1.51 hangs when initialised again after
// espeak_Terminate(), and what it holds is a few megabytes of voice data.
struct Engine {
	std::mutex mutex;
	bool initialised = false;
	int sampleRate = 0;
	std::string selectedVoice; // the voice espeak-ng has now, "" after init
	Collector *collector = nullptr;
};

Engine &engine()
{
	static Engine instance;
	return instance;
}

// Called by espeak-ng from inside espeak_Synth (synchronous mode), in the
// calling thread, with the engine lock held.
int synthCallback(short *wav, int sampleCount, espeak_EVENT *events)
{
	Collector *collector = engine().collector;
	if (!collector)
		return 1; // abort: nothing to collect into
	if (wav && sampleCount > 0)
		collector->audio.insert(collector->audio.end(), wav, wav + sampleCount);
	for (espeak_EVENT *event = events; event && event->type != espeakEVENT_LIST_TERMINATED;
	     ++event) {
		if (event->type == espeakEVENT_WORD) {
			collector->pendingWordStart = true;
		} else if (event->type == espeakEVENT_PHONEME) {
			// id.string is 8 bytes, NUL-terminated only when shorter.
			const char *name = event->id.string;
			size_t length = strnlen(name, sizeof(event->id.string));
			EspeakPhoneme phoneme{ std::string(name, length), event->sample,
				               collector->pendingWordStart };
			if (!collector->phonemes.empty() &&
			    phoneme.sample < collector->phonemes.back().sample)
				collector->outOfOrder = true;
			collector->phonemes.push_back(std::move(phoneme));
			collector->pendingWordStart = false;
		}
	}
	return 0;
}

int64_t halfSamplesToHtk(int64_t halfSamples, int sampleRate)
{
	const int64_t rate = 2 * int64_t{ sampleRate };
	return (halfSamples * kHtkUnitsPerSecond + rate / 2) / rate;
}

Status checkText(const std::string &text)
{
	if (text.find('\0') != std::string::npos)
		return Error(ErrorCode::InvalidArgument, "text to speak contains a NUL byte");
	if (text.find_first_not_of(" \t\r\n\f\v") == std::string::npos)
		return Error(ErrorCode::InvalidArgument, "text to speak is empty");
	return {};
}

bool endsInR(Phone phone)
{
	return phone == Phone::R || phone == Phone::Er;
}

// espeak-ng quietly ignores an unknown variant ("en-us+nobody" speaks plain
// en-us), which would also lose determinism: look the variant up among the
// installed ones (their identifiers are "!v/<file>"). Engine lock held.
Status checkVariant(const std::string &voice)
{
	size_t plus = voice.find('+');
	if (plus == std::string::npos)
		return {};
	const std::string identifier = "!v/" + voice.substr(plus + 1);
	espeak_VOICE spec{};
	spec.languages = "variant";
	for (const espeak_VOICE **v = espeak_ListVoices(&spec); v && *v; ++v) {
		if ((*v)->identifier && identifier == (*v)->identifier)
			return {};
	}
	return Error(ErrorCode::NotFound, "espeak-ng voice variant '" + voice.substr(plus + 1) +
	                                          "' not found (voice '" + voice + "')");
}

// espeak-ng 1.51 lets the phonemes of earlier clauses linger past the end of
// the current one in its phoneme list and reads them when it sizes pauses, so
// a pause (the final one included) could come out some 40 ms longer or shorter
// depending on what was spoken before ("different sentence" changes what
// follows, "ancient sentence" changes it back). Translating one fixed clause of
// the greatest length espeak-ng makes (it cuts clauses at about 800
// characters) before every synthesis leaves the same leftovers every time.
// Costs about 3 ms. Engine lock held.
void settleClauseState()
{
	static const std::string filler = [] {
		const std::string passage = "the north wind and the sun were disputing which was "
		                            "the stronger when a traveller came along wrapped in a "
		                            "warm cloak ";
		std::string text;
		while (text.size() < 1200)
			text += passage;
		return text + ".";
	}();
	const void *cursor = filler.c_str();
	while (cursor) {
		if (!espeak_TextToPhonemes(&cursor, espeakCHARS_UTF8, 0))
			break;
	}
}

// One synthesis into `collector`, in synchronous mode (espeak_Synth returns
// when the callback has had everything). Engine lock held.
espeak_ERROR synthesise(Engine &eng, const std::string &text, Collector &collector)
{
	settleClauseState();
	eng.collector = &collector;
	espeak_ERROR result = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0,
	                                   espeakCHARS_UTF8, nullptr, nullptr);
	eng.collector = nullptr;
	return result;
}

// Select voice and parameters before every call: another EspeakTts may have
// changed them since. Engine lock held.
Status select(Engine &eng, const std::string &voice, int wordsPerMinute)
{
	if (eng.selectedVoice != voice) {
		if (espeak_SetVoiceByName(voice.c_str()) != EE_OK)
			return Error(ErrorCode::NotFound,
			             "espeak-ng voice '" + voice + "' not found");
		eng.selectedVoice = voice;
	}
	// Punctuation and capitals are left at espeak-ng's defaults (announce
	// none): 1.51 reports an error for setting them in synchronous mode.
	const std::pair<espeak_PARAMETER, int> parameters[] = {
		{ espeakRATE, wordsPerMinute },
		{ espeakVOLUME, 100 },
		{ espeakPITCH, 50 },
		{ espeakRANGE, 50 },
		{ espeakWORDGAP, 0 },
	};
	for (const auto &[parameter, value] : parameters) {
		if (espeak_SetParameter(parameter, value, 0) != EE_OK)
			return Error(ErrorCode::Internal,
			             "espeak-ng refused parameter " + std::to_string(parameter));
	}
	return {};
}

// An ARPAbet phone and where it starts, in half samples so that the halves of
// a phoneme that stands for two phones stay exact.
struct PhoneStart {
	Phone phone;
	int64_t at;
};

// Map espeak-ng phonemes to ARPAbet phone starts; shared by the labels of
// speak() and the phone list of pronounce(), so that both follow one rule set.
Result<std::vector<PhoneStart>> arpabetStarts(std::span<const EspeakPhoneme> phonemes,
                                              int64_t sampleCount)
{
	std::vector<PhoneStart> starts;
	Phone lastInWord = Phone::Sil;
	for (size_t i = 0; i < phonemes.size(); ++i) {
		const EspeakPhoneme &phoneme = phonemes[i];
		int64_t begin = std::clamp<int64_t>(phoneme.sample, 0, sampleCount);
		int64_t end = i + 1 < phonemes.size()
		                      ? std::clamp<int64_t>(phonemes[i + 1].sample, 0, sampleCount)
		                      : sampleCount;
		if (end < begin)
			return Error(ErrorCode::Internal, "espeak-ng phoneme '" + phoneme.name +
			                                          "' at sample " +
			                                          std::to_string(phoneme.sample) +
			                                          " starts after the next");
		Result<std::span<const Phone>> mapped = fromEspeak(phoneme.name);
		if (!mapped)
			return mapped.error();
		std::span<const Phone> phones = *mapped;

		if (phoneme.wordStart)
			lastInWord = Phone::Sil;
		// espeak appends r (or linking r-) to an r-coloured vowel before a vowel
		// ("e@ r" aaron, "A@ r-" car is); the vowel's mapping has it already.
		if (phones.size() == 1 && phones[0] == Phone::R && endsInR(lastInWord))
			continue;
		if (phones.empty())
			continue; // ";": its time belongs to the phone before
		for (size_t k = 0; k < phones.size(); ++k) {
			int64_t at = 2 * begin + 2 * (end - begin) * static_cast<int64_t>(k) /
			                                 static_cast<int64_t>(phones.size());
			starts.push_back({ phones[k], at });
		}
		lastInWord = phones.back();
	}
	return starts;
}

// espeak-ng gives some phonemes no time of their own: an l after a vowel is
// made inside the vowel's transition ("O: l s" in "also", l and s at one
// sample). Such phones share the time of the phone before them equally (at the
// very start, of the phone after them); a pause without time is dropped.
std::vector<PhoneStart> shareZeroLength(const std::vector<PhoneStart> &starts, int64_t total)
{
	std::vector<PhoneStart> kept;
	for (size_t i = 0; i < starts.size(); ++i) {
		int64_t next = i + 1 < starts.size() ? starts[i + 1].at : total;
		if (starts[i].phone != Phone::Sil || next > starts[i].at)
			kept.push_back(starts[i]);
	}
	for (size_t i = 0; i < kept.size();) {
		size_t j = i + 1;
		while (j < kept.size() && kept[j].at == kept[i].at)
			++j;
		// kept[i, j) start together; kept[j - 1] has the time up to the next.
		if (j - i > 1) {
			const size_t first = i > 0 ? i - 1 : i;
			const int64_t from = kept[first].at;
			const int64_t to =
			        i > 0 ? kept[i].at : (j < kept.size() ? kept[j].at : total);
			const int64_t n = static_cast<int64_t>(j - i);
			for (int64_t k = 0; k < n; ++k)
				kept[first + static_cast<size_t>(k)].at =
				        from + (to - from) * k / n;
		}
		i = j;
	}
	return kept;
}

} // namespace

Result<std::vector<Label>> espeakPhonemesToLabels(std::span<const EspeakPhoneme> phonemes,
                                                  int64_t sampleCount, int sampleRate)
{
	if (sampleCount <= 0 || sampleRate <= 0)
		return Error(ErrorCode::InvalidArgument,
		             "phoneme labels need audio: " + std::to_string(sampleCount) +
		                     " samples at " + std::to_string(sampleRate) + " Hz");
	Result<std::vector<PhoneStart>> mapped = arpabetStarts(phonemes, sampleCount);
	if (!mapped)
		return mapped.error();
	const std::vector<PhoneStart> starts = shareZeroLength(*mapped, 2 * sampleCount);

	std::vector<Label> labels;
	auto append = [&](Phone phone, int64_t from, int64_t to) {
		int64_t start = halfSamplesToHtk(from, sampleRate);
		int64_t stop = halfSamplesToHtk(to, sampleRate);
		if (stop <= start)
			return; // shorter than 100 ns after sharing: nothing to label
		if (!labels.empty() && phone == Phone::Sil && labels.back().name == "sil") {
			labels.back().end = stop;
			return;
		}
		labels.push_back({ start, stop, std::string(phoneName(phone)) });
	};
	const int64_t total = 2 * sampleCount;
	if (starts.empty() || starts.front().at > 0)
		append(Phone::Sil, 0, starts.empty() ? total : starts.front().at);
	for (size_t i = 0; i < starts.size(); ++i)
		append(starts[i].phone, starts[i].at,
		       i + 1 < starts.size() ? starts[i + 1].at : total);
	return labels;
}

EspeakTts::EspeakTts(std::string voice, int wordsPerMinute, int sampleRate)
        : voice_(std::move(voice)), wordsPerMinute_(wordsPerMinute), sampleRate_(sampleRate)
{}

Result<std::unique_ptr<EspeakTts>> EspeakTts::create(const std::string &voice, int wordsPerMinute)
{
	if (wordsPerMinute < espeakRATE_MINIMUM || wordsPerMinute > espeakRATE_MAXIMUM)
		return Error(ErrorCode::InvalidArgument,
		             "espeak-ng speaking rate " + std::to_string(wordsPerMinute) +
		                     " is outside [80, 450] words per minute");
	if (voice.empty())
		return Error(ErrorCode::InvalidArgument, "espeak-ng voice name is empty");

	Engine &eng = engine();
	std::lock_guard lock(eng.mutex);
	if (!eng.initialised) {
		// DONT_EXIT: without it espeak-ng calls exit() when its data is missing.
		int rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr,
		                             espeakINITIALIZE_PHONEME_EVENTS |
		                                     espeakINITIALIZE_DONT_EXIT);
		if (rate <= 0)
			return Error(ErrorCode::Device,
			             "espeak-ng: cannot initialise (is espeak-ng-data installed?)");
		espeak_SetSynthCallback(synthCallback);
		eng.initialised = true;
		eng.sampleRate = rate;
		// espeak-ng 1.51 needs one synthesis before espeak_TextToPhonemes is used
		// much: after a thousand or so translations with no synthesis yet, later
		// syntheses report most phonemes at the sample of the next one.
		if (Status status = select(eng, "en-us", kDefaultRate); !status)
			return status.error();
		Collector warmUp;
		if (synthesise(eng, "warm up", warmUp) != EE_OK)
			return Error(ErrorCode::Device, "espeak-ng: the first synthesis failed");
		TH_LOG(EspeakTts, Debug) << "espeak-ng initialised, " << rate << " Hz";
	}
	const std::string name =
	        voice.find('+') == std::string::npos ? voice + "+" + kSteadyVariant : voice;
	if (Status status = checkVariant(name); !status)
		return status.error();
	if (Status status = select(eng, name, wordsPerMinute); !status)
		return status.error();
	return std::unique_ptr<EspeakTts>(new EspeakTts(name, wordsPerMinute, eng.sampleRate));
}

// The engine outlives every instance (see Engine).
EspeakTts::~EspeakTts() = default;

Result<Utterance> EspeakTts::speak(const std::string &text)
{
	if (Status status = checkText(text); !status)
		return status.error();

	Engine &eng = engine();
	Collector collector;
	{
		std::lock_guard lock(eng.mutex);
		// A fresh translator for every synthesis: espeak-ng 1.51's translator
		// carries state from earlier texts (after thousands of pronounce()
		// calls, say) that shifts timing by a few milliseconds. Loading another
		// language and then ours again builds it anew; about 1 ms.
		if (espeak_SetVoiceByName(kResetVoice) != EE_OK)
			return Error(ErrorCode::NotFound, std::string("espeak-ng voice '") +
			                                          kResetVoice + "' not found");
		eng.selectedVoice = kResetVoice;
		if (Status status = select(eng, voice_, wordsPerMinute_); !status)
			return status.error();
		espeak_ERROR result = synthesise(eng, text, collector);
		if (result != EE_OK)
			return Error(ErrorCode::Internal, "espeak-ng failed to synthesise '" +
			                                          text + "' (error " +
			                                          std::to_string(result) + ")");
	}
	if (collector.outOfOrder)
		return Error(ErrorCode::Internal,
		             "espeak-ng phoneme events went backwards for '" + text + "'");
	if (collector.audio.empty())
		return Error(ErrorCode::InvalidArgument,
		             "espeak-ng produced no audio for '" + text + "'");

	Result<std::vector<Label>> labels = espeakPhonemesToLabels(
	        collector.phonemes, static_cast<int64_t>(collector.audio.size()), sampleRate_);
	if (!labels)
		return labels.error().withContext("speaking '" + text + "'");

	Utterance utterance;
	utterance.sampleRate = sampleRate_;
	utterance.audio = std::move(collector.audio);
	utterance.phones = std::move(*labels);
	return utterance;
}

Result<std::vector<Phone>> EspeakTts::pronounce(const std::string &text)
{
	if (Status status = checkText(text); !status)
		return status.error();

	// espeak_TextToPhonemes writes mnemonics separated by one space and words
	// by two, with stress marks (' and ,) before stressed vowels.
	std::vector<EspeakPhoneme> phonemes;
	{
		Engine &eng = engine();
		std::lock_guard lock(eng.mutex);
		if (Status status = select(eng, voice_, wordsPerMinute_); !status)
			return status.error();
		const void *cursor = text.c_str();
		while (cursor) {
			const char *clause =
			        espeak_TextToPhonemes(&cursor, espeakCHARS_UTF8, ' ' << 8);
			if (!clause)
				break;
			bool wordStart = true;
			std::string_view rest(clause);
			while (!rest.empty()) {
				size_t space = rest.find(' ');
				std::string_view token = rest.substr(0, space);
				rest = space == std::string_view::npos ? std::string_view()
				                                       : rest.substr(space + 1);
				if (token.empty()) {
					wordStart = true;
					continue;
				}
				while (!token.empty() &&
				       (token.front() == '\'' || token.front() == ',' ||
				        token.front() == '%' || token.front() == '='))
					token.remove_prefix(1);
				// The translator marks extra length with a trailing ':'
				// ("i::" in "wii"); the phoneme is the one without it.
				if (token.size() > 1 && token.back() == ':' &&
				    !fromEspeak(token).ok())
					token.remove_suffix(1);
				if (token.empty())
					continue;
				// Each phoneme one sample long: only the order matters here.
				phonemes.push_back({ std::string(token),
				                     static_cast<int64_t>(phonemes.size()),
				                     wordStart });
				wordStart = false;
			}
		}
	}
	Result<std::vector<PhoneStart>> starts =
	        arpabetStarts(phonemes, static_cast<int64_t>(phonemes.size()));
	if (!starts)
		return starts.error().withContext("pronouncing '" + text + "'");
	std::vector<Phone> phones;
	for (const PhoneStart &start : *starts) {
		if (start.phone != Phone::Sil)
			phones.push_back(start.phone);
	}
	return phones;
}

} // namespace th
