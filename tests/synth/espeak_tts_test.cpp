#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "synth/speech/espeak_tts.h"

namespace th {
namespace {

std::string names(const std::vector<Phone> &phones)
{
	std::string out;
	for (Phone phone : phones)
		out += (out.empty() ? "" : " ") + std::string(phoneName(phone));
	return out;
}

std::string labelNames(const std::vector<Label> &labels, bool withSil = true)
{
	std::string out;
	for (const Label &label : labels) {
		if (withSil || label.name != "sil")
			out += (out.empty() ? "" : " ") + label.name;
	}
	return out;
}

std::unique_ptr<EspeakTts> makeTts()
{
	Result<std::unique_ptr<EspeakTts>> tts = EspeakTts::create();
	EXPECT_TRUE(tts.ok()) << (tts ? "" : tts.error().message());
	return tts ? std::move(*tts) : nullptr;
}

// Every invariant Utterance promises.
void expectWellFormed(const Utterance &u, const std::string &text)
{
	SCOPED_TRACE(text);
	ASSERT_GT(u.sampleRate, 0);
	ASSERT_FALSE(u.audio.empty());
	ASSERT_FALSE(u.phones.empty());
	const int64_t audioEnd =
	        (static_cast<int64_t>(u.audio.size()) * kHtkUnitsPerSecond + u.sampleRate / 2) /
	        u.sampleRate;
	EXPECT_EQ(u.phones.front().start, 0);
	EXPECT_EQ(u.phones.back().end, audioEnd);
	for (size_t i = 0; i < u.phones.size(); ++i) {
		const Label &label = u.phones[i];
		EXPECT_GT(label.end, label.start) << i;
		EXPECT_TRUE(phoneFromName(label.name).ok()) << label.name;
		if (i > 0) {
			EXPECT_EQ(label.start, u.phones[i - 1].end) << i;
			EXPECT_FALSE(label.name == "sil" && u.phones[i - 1].name == "sil") << i;
		}
	}
	// The labels survive the HTK writer and reader.
	Result<std::vector<Label>> parsed = parseHtkLabels(formatHtkLabels(u.phones), "utterance");
	ASSERT_TRUE(parsed.ok()) << parsed.error().message();
	EXPECT_EQ(parsed->size(), u.phones.size());
}

TEST(EspeakTts, SpeaksKnownWords)
{
	std::unique_ptr<EspeakTts> tts = makeTts();
	ASSERT_TRUE(tts);
	EXPECT_EQ(tts->voice(), "en-us+michel");
	EXPECT_EQ(tts->sampleRate(), 22050);
	struct Case {
		const char *text;
		const char *phones;
	} cases[] = {
		{ "bob", "b aa b" },        { "measure", "m eh zh er" },
		{ "church", "ch er ch" },   { "judge", "jh ah jh" },
		{ "thin", "th ih n" },      { "this", "dh ih s" },
		{ "sing", "s ih ng" },      { "boy", "b oy" },
		{ "how", "hh aw" },         { "yes", "y eh s" },
		{ "car", "k aa r" },        { "button", "b ah t ah n" },
		{ "also", "ao l s ow" }, // espeak gives this l no time of its own
		{ "value", "v ae l y uw" },
	};
	for (const Case &c : cases) {
		Result<Utterance> u = tts->speak(c.text);
		ASSERT_TRUE(u.ok()) << u.error().message();
		expectWellFormed(*u, c.text);
		EXPECT_EQ(labelNames(u->phones, false), c.phones) << c.text;
		EXPECT_EQ(u->phones.back().name, "sil") << "trailing silence";
	}
}

TEST(EspeakTts, AudioIsSpeechNotSilence)
{
	std::unique_ptr<EspeakTts> tts = makeTts();
	ASSERT_TRUE(tts);
	Result<Utterance> u = tts->speak("the quick brown fox jumps over the lazy dog");
	ASSERT_TRUE(u.ok()) << u.error().message();
	expectWellFormed(*u, "fox");
	const double seconds = static_cast<double>(u->audio.size()) / u->sampleRate;
	EXPECT_GT(seconds, 1.5);
	EXPECT_LT(seconds, 6.0);
	double energy = 0.0;
	int peak = 0;
	for (int16_t s : u->audio) {
		energy += static_cast<double>(s) * s;
		peak = std::max(peak, std::abs(static_cast<int>(s)));
	}
	const double rms = std::sqrt(energy / static_cast<double>(u->audio.size()));
	EXPECT_GT(rms, 300.0);
	EXPECT_GT(peak, 4000);

	// Vowels are louder than the pauses around them.
	auto segmentRms = [&](const Label &label) {
		size_t from = static_cast<size_t>(label.start * u->sampleRate / kHtkUnitsPerSecond);
		size_t to = static_cast<size_t>(label.end * u->sampleRate / kHtkUnitsPerSecond);
		to = std::min(to, u->audio.size());
		double e = 0.0;
		for (size_t i = from; i < to; ++i)
			e += static_cast<double>(u->audio[i]) * u->audio[i];
		return to > from ? std::sqrt(e / static_cast<double>(to - from)) : 0.0;
	};
	double vowel = 0.0, silence = 0.0;
	int vowels = 0;
	for (const Label &label : u->phones) {
		if (phoneClass(phoneFromName(label.name).value()) == PhoneClass::Vowel) {
			vowel += segmentRms(label);
			++vowels;
		}
	}
	silence = segmentRms(u->phones.back());
	ASSERT_GT(vowels, 8);
	EXPECT_GT(vowel / vowels, 10.0 * silence + 100.0);
}

TEST(EspeakTts, PausesAreSil)
{
	std::unique_ptr<EspeakTts> tts = makeTts();
	ASSERT_TRUE(tts);
	Result<Utterance> u = tts->speak("yes, no.");
	ASSERT_TRUE(u.ok()) << u.error().message();
	expectWellFormed(*u, "yes, no.");
	EXPECT_EQ(labelNames(u->phones, false), "y eh s n ow");
	// The comma's pause is a sil of its own, and a real pause, not a glitch.
	auto pause = std::find_if(u->phones.begin() + 1, u->phones.end(),
	                          [](const Label &label) { return label.name == "sil"; });
	ASSERT_NE(pause, u->phones.end());
	EXPECT_EQ((pause - 1)->name, "s");
	EXPECT_EQ((pause + 1)->name, "n");
	EXPECT_GT(pause->endSeconds() - pause->startSeconds(), 0.05);
}

TEST(EspeakTts, IsDeterministic)
{
	const std::string text = "she sells sea shells by the sea shore, then goes home.";
	std::unique_ptr<EspeakTts> tts = makeTts();
	ASSERT_TRUE(tts);
	Result<Utterance> first = tts->speak(text);
	ASSERT_TRUE(first.ok()) << first.error().message();
	// Other text in between, and another instance at another rate, must not
	// leave state behind.
	ASSERT_TRUE(tts->speak("something else entirely").ok());
	{
		Result<std::unique_ptr<EspeakTts>> fast = EspeakTts::create("en-us", 300);
		ASSERT_TRUE(fast.ok());
		Result<Utterance> quick = (*fast)->speak(text);
		ASSERT_TRUE(quick.ok());
		EXPECT_LT(quick->audio.size(), first->audio.size());
	}
	Result<Utterance> second = tts->speak(text);
	ASSERT_TRUE(second.ok());
	EXPECT_EQ(second->audio, first->audio);
	EXPECT_EQ(formatHtkLabels(second->phones), formatHtkLabels(first->phones));

	// With every instance gone and a new one made.
	tts.reset();
	std::unique_ptr<EspeakTts> again = makeTts();
	ASSERT_TRUE(again);
	Result<Utterance> third = again->speak(text);
	ASSERT_TRUE(third.ok());
	EXPECT_EQ(third->audio, first->audio);
	EXPECT_EQ(formatHtkLabels(third->phones), formatHtkLabels(first->phones));
}

TEST(EspeakTts, IsIndependentOfWhatWasSpokenBefore)
{
	// Texts that leave espeak-ng 1.51 in another state for pauses (found by
	// trial): without settling, the pauses of the next text change length.
	const std::string text = "yes, no. one two, three four";
	std::unique_ptr<EspeakTts> tts = makeTts();
	ASSERT_TRUE(tts);
	Result<Utterance> reference = tts->speak(text);
	ASSERT_TRUE(reference.ok());
	for (const char *before : { "different sentence", "ancient sentence", "elegant sentence",
	                            "hello", "different sentence." }) {
		ASSERT_TRUE(tts->speak(before).ok());
		ASSERT_TRUE(tts->pronounce(before).ok());
		Result<Utterance> u = tts->speak(text);
		ASSERT_TRUE(u.ok());
		EXPECT_EQ(u->audio, reference->audio) << "after '" << before << "'";
		EXPECT_EQ(formatHtkLabels(u->phones), formatHtkLabels(reference->phones))
		        << "after '" << before << "'";
	}
}

TEST(EspeakTts, InstancesInThreadsAreSerialised)
{
	const std::string texts[] = { "one two three four", "a different sentence here" };
	std::vector<Utterance> reference;
	{
		std::unique_ptr<EspeakTts> tts = makeTts();
		ASSERT_TRUE(tts);
		for (const std::string &text : texts)
			reference.push_back(tts->speak(text).value());
	}
	bool same[2] = { true, true };
	std::vector<std::thread> threads;
	for (int t = 0; t < 2; ++t) {
		threads.emplace_back([&, t] {
			Result<std::unique_ptr<EspeakTts>> tts = EspeakTts::create();
			if (!tts) {
				same[t] = false;
				return;
			}
			for (int i = 0; i < 4; ++i) {
				Result<Utterance> u = (*tts)->speak(texts[t]);
				same[t] = same[t] && u && u->audio == reference[t].audio &&
				          formatHtkLabels(u->phones) ==
				                  formatHtkLabels(reference[t].phones);
			}
		});
	}
	for (std::thread &thread : threads)
		thread.join();
	EXPECT_TRUE(same[0]);
	EXPECT_TRUE(same[1]);
}

TEST(EspeakTts, RejectsBadRequests)
{
	Result<std::unique_ptr<EspeakTts>> noVoice = EspeakTts::create("no-such-voice");
	ASSERT_FALSE(noVoice.ok());
	EXPECT_EQ(noVoice.error().code(), ErrorCode::NotFound);
	EXPECT_NE(noVoice.error().message().find("no-such-voice"), std::string::npos);
	EXPECT_EQ(EspeakTts::create("en-us", 79).error().code(), ErrorCode::InvalidArgument);
	EXPECT_EQ(EspeakTts::create("en-us", 451).error().code(), ErrorCode::InvalidArgument);
	EXPECT_EQ(EspeakTts::create("").error().code(), ErrorCode::InvalidArgument);
	EXPECT_EQ(EspeakTts::create("en-us+no-such-variant").error().code(), ErrorCode::NotFound);
	Result<std::unique_ptr<EspeakTts>> explicitVariant = EspeakTts::create("en-us+shelby");
	ASSERT_TRUE(explicitVariant.ok());
	EXPECT_EQ((*explicitVariant)->voice(), "en-us+shelby");

	std::unique_ptr<EspeakTts> tts = makeTts();
	ASSERT_TRUE(tts);
	for (const std::string &text :
	     { std::string(), std::string(" \n\t "), std::string("a\0b", 3) }) {
		Result<Utterance> u = tts->speak(text);
		ASSERT_FALSE(u.ok());
		EXPECT_EQ(u.error().code(), ErrorCode::InvalidArgument);
		EXPECT_EQ(tts->pronounce(text).error().code(), ErrorCode::InvalidArgument);
	}
	// A failed voice did not break the working instance.
	EXPECT_TRUE(tts->speak("still here").ok());
}

TEST(EspeakTts, PronounceMatchesSpeak)
{
	std::unique_ptr<EspeakTts> tts = makeTts();
	ASSERT_TRUE(tts);
	for (const char *text : { "bob", "button", "car is far away", "her eyes", "aaron",
	                          "the little bottle", "measure the garage" }) {
		Result<std::vector<Phone>> phones = tts->pronounce(text);
		ASSERT_TRUE(phones.ok()) << phones.error().message();
		Result<Utterance> u = tts->speak(text);
		ASSERT_TRUE(u.ok());
		EXPECT_EQ(names(*phones), labelNames(u->phones, false)) << text;
	}
	EXPECT_EQ(names(tts->pronounce("car is").value()), "k aa r ih z");
	EXPECT_EQ(names(tts->pronounce("car ride").value()), "k aa r r ay d");
	EXPECT_EQ(names(tts->pronounce("aaron").value()), "eh r ah n");
	EXPECT_EQ(names(tts->pronounce("wii").value()), "w iy");
}

// espeakPhonemesToLabels without espeak-ng: the mapping rules on their own.
std::vector<EspeakPhoneme> events(std::initializer_list<EspeakPhoneme> list)
{
	return list;
}

TEST(EspeakPhonemesToLabels, SplitsMergesAndDropsByRule)
{
	// 1000 Hz: one sample is 10000 HTK units.
	std::vector<EspeakPhoneme> phonemes = events({
	        { "k", 10, true },
	        { "A@", 20, false },
	        { "r-", 40, false }, // linking r after A@: already in it
	        { "I", 50, true },
	        { "z", 60, false },
	        { "_:", 70, false },
	        { "_", 80, false }, // pauses merge
	        { "r", 90, true },  // a new word's r stays
	        { "i:", 100, false },
	        { ";", 110, false },  // joins i:
	        { "n-", 120, false }, // halves
	});
	Result<std::vector<Label>> labels = espeakPhonemesToLabels(phonemes, 140, 1000);
	ASSERT_TRUE(labels.ok()) << labels.error().message();
	EXPECT_EQ(formatHtkLabels(*labels), "0 100000 sil\n"
	                                    "100000 200000 k\n"
	                                    "200000 300000 aa\n"
	                                    "300000 500000 r\n"
	                                    "500000 600000 ih\n"
	                                    "600000 700000 z\n"
	                                    "700000 900000 sil\n"
	                                    "900000 1000000 r\n"
	                                    "1000000 1200000 iy\n"
	                                    "1200000 1300000 ah\n"
	                                    "1300000 1400000 n\n");
}

TEST(EspeakPhonemesToLabels, EdgeCases)
{
	// No events: all silence.
	Result<std::vector<Label>> empty = espeakPhonemesToLabels({}, 50, 1000);
	ASSERT_TRUE(empty.ok());
	EXPECT_EQ(formatHtkLabels(*empty), "0 500000 sil\n");

	// A zero-length phone shares the time of the one before; a final "_" at
	// the very end of the audio leaves no label; events past the end are
	// clamped.
	Result<std::vector<Label>> zero = espeakPhonemesToLabels(events({ { "b", 0, true },
	                                                                  { "t", 10, false },
	                                                                  { "0", 10, false },
	                                                                  { "_", 30, false },
	                                                                  { "_", 31, false } }),
	                                                         30, 1000);
	ASSERT_TRUE(zero.ok()) << zero.error().message();
	EXPECT_EQ(formatHtkLabels(*zero), "0 50000 b\n50000 100000 t\n100000 300000 aa\n");

	// Two timeless phones after one: three equal parts. At the very start: the
	// time of the phone after.
	Result<std::vector<Label>> run = espeakPhonemesToLabels(events({ { "O:", 0, true },
	                                                                 { "l", 30, false },
	                                                                 { "l", 30, false },
	                                                                 { "s", 30, false } }),
	                                                        40, 1000);
	ASSERT_TRUE(run.ok());
	EXPECT_EQ(formatHtkLabels(*run),
	          "0 100000 ao\n100000 200000 l\n200000 300000 l\n300000 400000 s\n");
	Result<std::vector<Label>> atStart = espeakPhonemesToLabels(
	        events({ { "l", 0, true }, { "s", 0, false }, { "_", 20, false } }), 40, 1000);
	ASSERT_TRUE(atStart.ok());
	EXPECT_EQ(formatHtkLabels(*atStart), "0 100000 l\n100000 200000 s\n200000 400000 sil\n");

	// The r rule needs the vowel in the same word: "e@" then a word-initial r.
	Result<std::vector<Label>> rr = espeakPhonemesToLabels(events({ { "e@", 0, true },
	                                                                { "r", 10, true },
	                                                                { "3:", 20, false },
	                                                                { "r", 30, false } }),
	                                                       40, 1000);
	ASSERT_TRUE(rr.ok());
	EXPECT_EQ(formatHtkLabels(*rr), "0 50000 eh\n50000 100000 r\n100000 200000 r\n"
	                                "200000 400000 er\n");

	Result<std::vector<Label>> unknown =
	        espeakPhonemesToLabels(events({ { "b", 0, true }, { "Q9", 5, false } }), 10, 1000);
	ASSERT_FALSE(unknown.ok());
	EXPECT_NE(unknown.error().message().find("'Q9'"), std::string::npos);

	Result<std::vector<Label>> backwards =
	        espeakPhonemesToLabels(events({ { "b", 5, true }, { "0", 2, false } }), 10, 1000);
	ASSERT_FALSE(backwards.ok());
	EXPECT_EQ(backwards.error().code(), ErrorCode::Internal);

	EXPECT_EQ(espeakPhonemesToLabels({}, 0, 1000).error().code(), ErrorCode::InvalidArgument);
	EXPECT_EQ(espeakPhonemesToLabels({}, 10, 0).error().code(), ErrorCode::InvalidArgument);
}

} // namespace
} // namespace th
