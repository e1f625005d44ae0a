// PhoneRecognizer: pocketsphinx's phone loop, streaming, on the fixture
// corpus's takes (espeak-ng's voice: the synthetic talker's), against their
// true phone labels. The recogniser's options were chosen on another fixture
// session (phone_recognizer.h), not on these takes.

#include <cstdio>

#include <gtest/gtest.h>

#include "capture/corpus.h"
#include "platform/htk_label.h"
#include "platform/wav.h"
#include "synth/speech/phone_recognizer.h"
#include "synth/speech/recognition_evaluation.h"

namespace th {
namespace {

const fs::path kCorpus = fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus";

std::unique_ptr<PhoneRecognizer> makeRecognizer()
{
	Result<std::unique_ptr<PhoneRecognizer>> r = PhoneRecognizer::create();
	EXPECT_TRUE(r) << r.error().message();
	return r ? std::move(*r) : nullptr;
}

TEST(PhoneRecognizer, FedInBlocksItEndsWithTheWholeClipsPhonesContiguousToTheEnd)
{
	Result<AudioClip> audio = readWav(kCorpus / "takes" / "s0002" / "audio.wav");
	ASSERT_TRUE(audio);
	std::unique_ptr<PhoneRecognizer> whole = makeRecognizer(), blocks = makeRecognizer();
	ASSERT_TRUE(whole && blocks);
	Result<std::vector<Label>> a =
	        recognisePhones(*whole, audio->samples, audio->sampleRate, audio->channels);
	ASSERT_TRUE(a) << a.error().message();

	ASSERT_TRUE(blocks->start(audio->sampleRate, audio->channels));
	const size_t block = static_cast<size_t>(audio->sampleRate / 100); // 10 ms, mono
	double lastEnd = 0;
	for (size_t at = 0; at < audio->samples.size(); at += block) {
		const size_t n = std::min(block, audio->samples.size() - at);
		ASSERT_TRUE(blocks->feed(std::span(audio->samples).subspan(at, n)));
		// The hypothesis grows with the audio and never runs ahead of it.
		const std::vector<Label> h = blocks->hypothesis();
		if (!h.empty()) {
			EXPECT_LE(h.back().endSeconds(), blocks->seconds() + 1e-9);
			EXPECT_GE(h.back().endSeconds(), lastEnd - 1e-9);
			lastEnd = h.back().endSeconds();
		}
	}
	Result<std::vector<Label>> b = blocks->finish();
	ASSERT_TRUE(b) << b.error().message();
	ASSERT_EQ(a->size(), b->size());
	for (size_t i = 0; i < a->size(); ++i) {
		EXPECT_EQ((*a)[i].name, (*b)[i].name) << "label " << i;
		EXPECT_EQ((*a)[i].start, (*b)[i].start) << "label " << i;
		EXPECT_EQ((*a)[i].end, (*b)[i].end) << "label " << i;
	}
	// Contiguous from 0 to the end of the audio, in the project's phones.
	EXPECT_EQ(b->front().start, 0);
	for (size_t i = 1; i < b->size(); ++i) {
		EXPECT_EQ((*b)[i].start, (*b)[i - 1].end);
		EXPECT_NE((*b)[i].name, (*b)[i - 1].name) << "runs are merged";
	}
	EXPECT_NEAR(b->back().endSeconds(),
	            static_cast<double>(audio->frames()) / audio->sampleRate, 1e-6);
}

TEST(PhoneRecognizer, OnTheFixtureTakesItsErrorsAndItsSecondThoughtsAreBounded)
{
	Result<Corpus> corpus = Corpus::open(kCorpus);
	ASSERT_TRUE(corpus);
	Result<RecognitionEvaluation> e = evaluateRecognition(*corpus, "phones.lab", {}, {});
	ASSERT_TRUE(e) << e.error().message();
	std::printf("phone error rate %.3f (%d edits over %d true phones, %zu takes); matched "
	            "phones' boundaries: median %.1f ms; the partial hypothesis agrees with the "
	            "final at 100 / 250 / 500 ms: %.3f / %.3f / %.3f\n",
	            e->phoneErrorRate(), e->edits, e->truthPhones, e->takes, e->boundaries.medianMs,
	            e->stability[100], e->stability[250], e->stability[500]);
	// Measured (docs/speech.md): 0.763, a median of 10.9 ms, and 0.808, 0.968, 0.999.
	EXPECT_EQ(e->takes, 12u);
	EXPECT_LT(e->phoneErrorRate(), 0.85);
	EXPECT_LT(e->boundaries.medianMs, 20.0);
	EXPECT_GT(e->stability[250], 0.93);
	EXPECT_GT(e->stability[500], 0.99);
	// Half a second behind, it no longer changes its mind more than it did at 250 ms.
	EXPECT_GE(e->stability[500], e->stability[250]);
}

TEST(PhoneRecognizer, RefusesAMissingModelAndMisuse)
{
	PhoneRecognizerOptions o;
	o.phoneLm = "/nonexistent/phone.lm.bin";
	Result<std::unique_ptr<PhoneRecognizer>> r = PhoneRecognizer::create(o);
	ASSERT_FALSE(r);
	EXPECT_EQ(r.error().code(), ErrorCode::NotFound);
	EXPECT_NE(r.error().message().find("/nonexistent/phone.lm.bin"), std::string::npos);

	std::unique_ptr<PhoneRecognizer> p = makeRecognizer();
	ASSERT_TRUE(p);
	const std::vector<int16_t> three(3, 0);
	EXPECT_FALSE(p->feed(three)); // before start()
	EXPECT_FALSE(p->start(4000, 1));
	ASSERT_TRUE(p->start(16000, 2));
	EXPECT_FALSE(p->feed(three)); // not whole stereo frames
	EXPECT_TRUE(p->finish());
}

} // namespace
} // namespace th
