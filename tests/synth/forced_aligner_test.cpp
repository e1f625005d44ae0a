#include <cmath>
#include <numbers>
#include <optional>
#include <thread>

#include <gtest/gtest.h>

#include "synth/speech/alignment_error.h"
#include "synth/speech/forced_aligner.h"

namespace th {
namespace {

const fs::path kCorpus = fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus";

std::string speechNames(const std::vector<Label> &labels)
{
	std::string out;
	for (const Label &label : labels)
		if (label.name != "sil")
			out += (out.empty() ? "" : " ") + label.name;
	return out;
}

struct Take {
	AudioClip audio;
	std::string transcript;
	std::vector<Label> truth;
};

Take loadTake(const std::string &id)
{
	const fs::path dir = kCorpus / "takes" / id;
	Take take;
	Result<AudioClip> audio = readWav(dir / "audio.wav");
	Result<std::string> text = readFile(dir / "transcript.txt");
	Result<std::vector<Label>> truth = readHtkLabels(dir / "phones.lab");
	EXPECT_TRUE(audio && text && truth) << "committed fixture take " << id << " unreadable";
	if (audio && text && truth) {
		take.audio = std::move(*audio);
		take.transcript = std::move(*text);
		take.truth = std::move(*truth);
	}
	return take;
}

// The labels align() promises: contiguous from 0 to the end of the audio, in
// the project's phone set, no two pauses in a row.
void expectWellFormed(const std::vector<Label> &labels, const AudioClip &audio)
{
	ASSERT_FALSE(labels.empty());
	EXPECT_EQ(labels.front().start, 0);
	const auto frames = static_cast<int64_t>(audio.frames());
	EXPECT_EQ(labels.back().end,
	          (frames * kHtkUnitsPerSecond + audio.sampleRate - 1) / audio.sampleRate);
	for (size_t i = 0; i < labels.size(); ++i) {
		EXPECT_LT(labels[i].start, labels[i].end) << i;
		EXPECT_TRUE(phoneFromName(labels[i].name).ok()) << labels[i].name;
		if (i > 0) {
			EXPECT_EQ(labels[i].start, labels[i - 1].end) << i;
			EXPECT_FALSE(labels[i].name == "sil" && labels[i - 1].name == "sil") << i;
		}
	}
}

class ForcedAlignerTest : public ::testing::Test
{
protected:
	static void SetUpTestSuite()
	{
		Result<std::unique_ptr<ForcedAligner>> aligner = ForcedAligner::create();
		ASSERT_TRUE(aligner.ok()) << aligner.error().message();
		aligner_ = std::move(*aligner).release();
	}
	static void TearDownTestSuite()
	{
		delete aligner_;
		aligner_ = nullptr;
	}
	static ForcedAligner *aligner_;
};

ForcedAligner *ForcedAlignerTest::aligner_ = nullptr;

// Three committed fixture takes (two of them the corpus's hardest), against
// espeak-ng's own phone times. On all 12 committed takes the mean error is
// 14.2 ms with 95% within 50 ms, bias -6 ms (15.6 ms and 94% with free
// pauses).
TEST_F(ForcedAlignerTest, AlignsFixtureTakesCloseToGroundTruth)
{
	std::vector<BoundaryOffset> offsets;
	for (const char *id : { "s0001", "s0004", "s0008" }) {
		SCOPED_TRACE(id);
		const Take take = loadTake(id);
		Result<std::vector<Label>> labels = aligner_->align(take.audio, take.transcript);
		ASSERT_TRUE(labels.ok()) << labels.error().message();
		expectWellFormed(*labels, take.audio);
		EXPECT_EQ(speechNames(*labels), speechNames(take.truth));
		const BoundaryComparison c = compareBoundaries(take.truth, *labels);
		EXPECT_TRUE(c.samePhones);
		offsets.insert(offsets.end(), c.offsets.begin(), c.offsets.end());
	}
	const BoundaryStats s = boundaryStats(offsets);
	EXPECT_GT(s.count, 50u);
	EXPECT_LT(s.meanMs, 30.0);
	EXPECT_GE(s.within50, 0.8);
	// The one-frame shift takes out half of the decoder's early bias.
	EXPECT_LT(std::abs(s.biasMs), 15.0);
}

// Pauses cost 100 nats by default: the silent closures of the committed takes
// stay inside their stops (their labels have no inner pause), while a real
// pause, 400 ms spliced in after the first word, is found where it is.
TEST_F(ForcedAlignerTest, FindsRealPausesNotStopClosures)
{
	auto innerPauses = [](const std::vector<Label> &labels) {
		int n = 0;
		for (size_t i = 1; i + 1 < labels.size(); ++i)
			n += labels[i].name == "sil";
		return n;
	};
	ForcedAlignerOptions freeOptions;
	freeOptions.pausePenaltyNats = 0.0;
	Result<std::unique_ptr<ForcedAligner>> freePauses = ForcedAligner::create(freeOptions);
	ASSERT_TRUE(freePauses.ok()) << freePauses.error().message();
	int costly = 0, costless = 0;
	for (const char *id : { "s0001", "s0002", "s0004", "s0008" }) {
		const Take take = loadTake(id);
		ASSERT_EQ(innerPauses(take.truth), 0) << id;
		Result<std::vector<Label>> a = aligner_->align(take.audio, take.transcript);
		Result<std::vector<Label>> b = (*freePauses)->align(take.audio, take.transcript);
		ASSERT_TRUE(a.ok() && b.ok()) << id;
		costly += innerPauses(*a);
		costless += innerPauses(*b);
	}
	EXPECT_LE(costly, 1);
	EXPECT_GE(costless, costly + 3);

	// "but | you he ...": the pause goes after the /t/ of "but".
	const Take take = loadTake("s0001");
	ASSERT_EQ(take.truth[3].name, "t");
	const double at = take.truth[3].endSeconds();
	const auto cut = static_cast<size_t>(std::lround(at * take.audio.sampleRate));
	AudioClip paused = take.audio;
	std::vector<int16_t> gap(static_cast<size_t>(0.4 * take.audio.sampleRate));
	uint32_t noise = 12345;
	for (int16_t &v : gap) { // a quiet room, not digital silence
		noise = noise * 1664525u + 1013904223u;
		v = static_cast<int16_t>(static_cast<int>(noise >> 28) - 8);
	}
	paused.samples.insert(paused.samples.begin() + static_cast<std::ptrdiff_t>(cut),
	                      gap.begin(), gap.end());
	Result<std::vector<Label>> labels = aligner_->align(paused, take.transcript);
	ASSERT_TRUE(labels.ok()) << labels.error().message();
	EXPECT_EQ(speechNames(*labels), speechNames(take.truth));
	double overlap = 0.0;
	for (size_t i = 1; i + 1 < labels->size(); ++i) {
		const Label &l = (*labels)[i];
		if (l.name == "sil")
			overlap += std::max(0.0, std::min(l.endSeconds(), at + 0.4) -
			                                 std::max(l.startSeconds(), at));
	}
	EXPECT_GT(overlap, 0.3) << formatHtkLabels(*labels);
}

// Interleaved stereo at another rate is the same speech: the same phones,
// boundaries within a frame or two of the mono alignment.
TEST_F(ForcedAlignerTest, StereoAt48kHzAlignsLikeMono)
{
	const Take take = loadTake("s0005");
	Result<std::vector<int16_t>> up =
	        resampleToMono(take.audio.samples, take.audio.sampleRate, 1, 48000);
	ASSERT_TRUE(up.ok()) << up.error().message();
	std::vector<int16_t> stereo;
	for (int16_t v : *up) {
		stereo.push_back(v);
		stereo.push_back(static_cast<int16_t>(v / 2));
	}
	Result<std::vector<Label>> mono = aligner_->align(take.audio, take.transcript);
	Result<std::vector<Label>> wide = aligner_->align(stereo, 48000, 2, take.transcript);
	ASSERT_TRUE(mono.ok() && wide.ok());
	EXPECT_EQ(speechNames(*wide), speechNames(*mono));
	const BoundaryStats s = boundaryStats(compareBoundaries(*mono, *wide).offsets);
	EXPECT_LT(s.maxMs, 25.0);
}

// Concurrent calls use decoders of their own and agree with serial ones.
TEST_F(ForcedAlignerTest, ConcurrentCallsGiveTheSerialResult)
{
	const Take a = loadTake("s0002"), b = loadTake("s0003");
	Result<std::vector<Label>> serialA = aligner_->align(a.audio, a.transcript);
	Result<std::vector<Label>> serialB = aligner_->align(b.audio, b.transcript);
	ASSERT_TRUE(serialA.ok() && serialB.ok());
	std::optional<Result<std::vector<Label>>> parallelA, parallelB;
	std::thread t([&] { parallelA.emplace(aligner_->align(a.audio, a.transcript)); });
	parallelB.emplace(aligner_->align(b.audio, b.transcript));
	t.join();
	ASSERT_TRUE(parallelA->ok() && parallelB->ok());
	EXPECT_EQ(formatHtkLabels(**parallelA), formatHtkLabels(*serialA));
	EXPECT_EQ(formatHtkLabels(**parallelB), formatHtkLabels(*serialB));
}

TEST_F(ForcedAlignerTest, RejectsMissingAudioAndWords)
{
	const Take take = loadTake("s0001");
	Result<std::vector<Label>> none = aligner_->align({}, 22050, 1, take.transcript);
	ASSERT_FALSE(none.ok());
	EXPECT_EQ(none.error().code(), ErrorCode::InvalidArgument);
	EXPECT_NE(none.error().message().find("no audio"), std::string::npos);

	const std::vector<int16_t> blip(1000, 0); // 45 ms
	Result<std::vector<Label>> brief = aligner_->align(blip, 22050, 1, "hello");
	ASSERT_FALSE(brief.ok());
	EXPECT_NE(brief.error().message().find("too short"), std::string::npos);

	Result<std::vector<Label>> empty = aligner_->align(take.audio, " ,.;! ");
	ASSERT_FALSE(empty.ok());
	EXPECT_EQ(empty.error().code(), ErrorCode::InvalidArgument);
	EXPECT_NE(empty.error().message().find("no words"), std::string::npos);

	Result<std::vector<Label>> badRate = aligner_->align(take.audio.samples, 0, 1, "hello");
	EXPECT_FALSE(badRate.ok());
	Result<std::vector<Label>> oddChannels =
	        aligner_->align(std::vector<int16_t>(4001), 16000, 2, "hello");
	EXPECT_FALSE(oddChannels.ok());
}

// Half a second cannot hold forty words: no path through the grammar, and the
// error says so rather than returning a partial labelling.
TEST_F(ForcedAlignerTest, ReportsAnAlignmentFailure)
{
	std::vector<int16_t> hum(8000);
	for (size_t i = 0; i < hum.size(); ++i)
		hum[i] = static_cast<int16_t>(3000 * std::sin(2 * std::numbers::pi * 220 *
		                                              static_cast<double>(i) / 16000));
	std::string words;
	for (int i = 0; i < 40; ++i)
		words += "extraordinary ";
	Result<std::vector<Label>> r = aligner_->align(hum, 16000, 1, words);
	ASSERT_FALSE(r.ok());
	EXPECT_EQ(r.error().code(), ErrorCode::Internal);
	EXPECT_NE(r.error().message().find("alignment failed"), std::string::npos)
	        << r.error().message();
}

TEST_F(ForcedAlignerTest, PronouncesFromTheDictionaryAndEspeak)
{
	Result<std::vector<WordPronunciations>> w =
	        aligner_->pronunciations("The QUICK, 'zorblatt' don't-stop.");
	ASSERT_TRUE(w.ok()) << w.error().message();
	ASSERT_EQ(w->size(), 5u);
	EXPECT_EQ((*w)[0].word, "the");
	EXPECT_GE((*w)[0].alternatives.size(), 2u); // dh ah, dh iy
	EXPECT_EQ((*w)[1].word, "quick");
	EXPECT_EQ((*w)[2].word, "zorblatt"); // not in the dictionary: espeak-ng's
	ASSERT_EQ((*w)[2].alternatives.size(), 1u);
	EXPECT_EQ((*w)[2].alternatives[0].front(), Phone::Z);
	EXPECT_EQ((*w)[3].word, "don't");
	EXPECT_EQ((*w)[4].word, "stop");

	const std::string g = alignmentGrammar(*w, 0.0);
	EXPECT_EQ(g.rfind("#JSGF V1.0;", 0), 0u);
	EXPECT_NE(g.find("( p_dh p_ah | p_dh p_iy ) [ sil ]"), std::string::npos) << g;
	EXPECT_NE(g.find("= [ sil ] ( p_dh"), std::string::npos) << g;

	// A costly pause weighs the silence branch by exp(-penalty) between words
	// only; the ends keep their free silence.
	const std::string costly = alignmentGrammar(*w, 100.0);
	EXPECT_NE(costly.find("= [ sil ] ( p_dh"), std::string::npos) << costly;
	EXPECT_NE(costly.find("p_dh p_iy ) ( /3.72008e-44/ sil | /1/ <NULL> ) ("),
	          std::string::npos)
	        << costly;
	EXPECT_NE(costly.find("p_aa p_p ) [ sil ] ;"), std::string::npos) << costly;
	EXPECT_EQ(costly.find("p_aa p_p ) ( /"), std::string::npos) << costly;
}

TEST(ForcedAlignerCreateTest, RejectsBadModelDictionaryAndBeams)
{
	ForcedAlignerOptions noModel;
	noModel.modelDir = "/nonexistent/model";
	Result<std::unique_ptr<ForcedAligner>> a = ForcedAligner::create(noModel);
	ASSERT_FALSE(a.ok());
	EXPECT_EQ(a.error().code(), ErrorCode::NotFound);
	EXPECT_NE(a.error().message().find("/nonexistent/model"), std::string::npos);

	ForcedAlignerOptions badPause;
	badPause.pausePenaltyNats = 101.0;
	Result<std::unique_ptr<ForcedAligner>> p = ForcedAligner::create(badPause);
	ASSERT_FALSE(p.ok());
	EXPECT_EQ(p.error().code(), ErrorCode::InvalidArgument);
	EXPECT_NE(p.error().message().find("pause penalty"), std::string::npos);

	ForcedAlignerOptions noDict;
	noDict.dictionary = "/nonexistent/dict.dict";
	Result<std::unique_ptr<ForcedAligner>> b = ForcedAligner::create(noDict);
	ASSERT_FALSE(b.ok());
	EXPECT_NE(b.error().message().find("/nonexistent/dict.dict"), std::string::npos);

	ForcedAlignerOptions badBeam;
	badBeam.beam = 2;
	Result<std::unique_ptr<ForcedAligner>> c = ForcedAligner::create(badBeam);
	ASSERT_FALSE(c.ok());
	EXPECT_EQ(c.error().code(), ErrorCode::InvalidArgument);
}

// libswresample keeps time: a click stays where it was, a tone keeps its pitch.
TEST(ResampleTest, KeepsTimingAndPitch)
{
	const int inRate = 22050;
	std::vector<int16_t> click(inRate, 0); // 1 s
	click[11025] = 30000;                  // at 0.5 s
	Result<std::vector<int16_t>> out = resampleToMono(click, inRate, 1, 16000);
	ASSERT_TRUE(out.ok());
	EXPECT_EQ(out->size(), 16000u);
	const auto peak = std::max_element(out->begin(), out->end()) - out->begin();
	EXPECT_NEAR(static_cast<double>(peak), 8000.0, 1.0);

	std::vector<int16_t> tone(2 * inRate); // 440 Hz stereo, channels in antiphase halves
	for (int i = 0; i < inRate; ++i) {
		const double v = 10000 * std::sin(2 * std::numbers::pi * 440 * i / inRate);
		tone[2 * static_cast<size_t>(i)] = static_cast<int16_t>(v);
		tone[2 * static_cast<size_t>(i) + 1] = static_cast<int16_t>(v / 3);
	}
	Result<std::vector<int16_t>> mono = resampleToMono(tone, inRate, 2, 16000);
	ASSERT_TRUE(mono.ok());
	int crossings = 0;
	for (size_t i = 1; i < mono->size(); ++i)
		crossings += ((*mono)[i - 1] < 0) != ((*mono)[i] < 0);
	EXPECT_NEAR(crossings, 880, 3);
	int peakValue = *std::max_element(mono->begin(), mono->end());
	EXPECT_NEAR(peakValue, (10000 + 10000 / 3) / 2, 200); // the channels' average

	EXPECT_FALSE(resampleToMono(tone, 0, 2, 16000).ok());
	EXPECT_FALSE(resampleToMono(tone, inRate, 8, 16000).ok()); // not whole frames
}

} // namespace
} // namespace th
