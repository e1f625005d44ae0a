// The recogniser adapted to the speaker (speaker_adaptation.h): the sendump
// reader and the mixture weight writer on files made here and on Debian's
// model, and the adaptation itself on the committed fixture corpus (the
// synthetic talker, espeak-ng's voice): adapted to takes 1-10, it must
// recognise the held-out takes 11-12 better than Debian's model does.
// sphinxtrain's programs are installed by scripts/install-deps.sh; without
// them the adaptation tests skip.

#include <cmath>
#include <cstring>
#include <fstream>

#include <gtest/gtest.h>

#include "capture/corpus.h"
#include "platform/file.h"
#include "platform/htk_label.h"
#include "platform/wav.h"
#include "synth/speech/alignment_error.h"
#include "synth/speech/phone_recognizer.h"
#include "synth/speech/speaker_adaptation.h"
#include "temp_dir.h"

namespace th {
namespace {

const fs::path kCorpus = fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus";

void putU32(std::string &out, uint32_t v)
{
	char b[4];
	std::memcpy(b, &v, 4);
	out.append(b, 4);
}

void putString(std::string &out, const std::string &s)
{
	putU32(out, static_cast<uint32_t>(s.size() + 1));
	out += s;
	out += '\0';
}

// A sendump as pocketsphinx's writer lays it out: header strings, the counts,
// then the bytes stream by stream, codeword by codeword, senone by senone.
std::string sendump(uint32_t streams, uint32_t codewords, uint32_t senones,
                    const std::vector<uint8_t> &bytes)
{
	std::string out;
	putString(out, "BEGIN FILE FORMAT DESCRIPTION");
	putString(out, "(int32) <#codewords>");
	putString(out, "END FILE FORMAT DESCRIPTION");
	putString(out, "cluster_count 0");
	putString(out, "feature_count " + std::to_string(streams));
	putU32(out, 0);
	putU32(out, codewords);
	putU32(out, senones);
	out.append(reinterpret_cast<const char *>(bytes.data()), bytes.size());
	return out;
}

bool haveSphinxtrain()
{
	const SpeakerAdaptationOptions o;
	std::error_code ec;
	return fs::is_regular_file(o.sphinxtrainDir / "bw", ec) &&
	       fs::is_regular_file(o.sphinxtrainDir / "map_adapt", ec) &&
	       fs::is_regular_file(o.sphinxFe, ec) && fs::is_regular_file(o.mdefConvert, ec);
}

TEST(Sendump, ExpandsEachByteToItsWeightInSphinxtrainsOrder)
{
	test::TempDir dir;
	// 2 streams, 3 codewords, 2 senones: byte (f, c, s) = 10f + 3c + s.
	std::vector<uint8_t> bytes;
	for (uint32_t f = 0; f < 2; ++f)
		for (uint32_t c = 0; c < 3; ++c)
			for (uint32_t s = 0; s < 2; ++s)
				bytes.push_back(static_cast<uint8_t>(10 * f + 3 * c + s));
	ASSERT_TRUE(writeFileAtomic(dir / "sendump", sendump(2, 3, 2, bytes)));
	Result<MixtureWeights> m = readSendump(dir / "sendump");
	ASSERT_TRUE(m) << m.error().message();
	EXPECT_EQ(m->senones, 2u);
	EXPECT_EQ(m->streams, 2u);
	EXPECT_EQ(m->codewords, 3u);
	ASSERT_EQ(m->weights.size(), 12u);
	for (uint32_t s = 0; s < 2; ++s)
		for (uint32_t f = 0; f < 2; ++f)
			for (uint32_t c = 0; c < 3; ++c) {
				const int b = static_cast<int>(10 * f + 3 * c + s);
				const double expected = std::pow(1.0001, -(b << 10));
				EXPECT_NEAR(m->weights[(s * 2 + f) * 3 + c], expected,
				            expected * 1e-5)
				        << "senone " << s << " stream " << f << " codeword " << c;
			}
}

TEST(Sendump, RefusesAFileWhoseSizeDisagreesWithItsHeaderBeforeAllocating)
{
	test::TempDir dir;
	std::vector<uint8_t> bytes(2 * 3 * 2, 7);
	std::string file = sendump(2, 3, 2, bytes);
	ASSERT_TRUE(writeFileAtomic(dir / "short", file.substr(0, file.size() - 1)));
	Result<MixtureWeights> m = readSendump(dir / "short");
	ASSERT_FALSE(m);
	EXPECT_EQ(m.error().code(), ErrorCode::Corrupt);
	EXPECT_NE(m.error().message().find((dir / "short").string()), std::string::npos);

	// A header claiming a billion senones is refused before anything is
	// allocated for it.
	ASSERT_TRUE(writeFileAtomic(dir / "huge", sendump(2, 3, 1u << 30, bytes)));
	m = readSendump(dir / "huge");
	ASSERT_FALSE(m);
	EXPECT_EQ(m.error().code(), ErrorCode::Corrupt);

	ASSERT_TRUE(writeFileAtomic(dir / "cut", file.substr(0, 30)));
	m = readSendump(dir / "cut");
	ASSERT_FALSE(m);
	EXPECT_EQ(m.error().code(), ErrorCode::Corrupt);
}

TEST(Sendump, DebiansModelHasMixturesWhoseWeightsSumToOne)
{
	const fs::path path = fs::path(kPocketsphinxModelDir) / "sendump";
	if (!fs::exists(path))
		GTEST_SKIP() << path << " absent (pocketsphinx-en-us)";
	Result<MixtureWeights> m = readSendump(path);
	ASSERT_TRUE(m) << m.error().message();
	EXPECT_EQ(m->streams, 3u);
	EXPECT_EQ(m->codewords, 128u);
	EXPECT_GT(m->senones, 1000u);
	// Each senone's mixture, in each stream, is a distribution: quantised to
	// 1024 steps of 1.0001 (10% a step), its sum stays near 1.
	double worst = 0;
	for (uint32_t s = 0; s < m->senones; ++s)
		for (uint32_t f = 0; f < m->streams; ++f) {
			double sum = 0;
			for (uint32_t c = 0; c < m->codewords; ++c)
				sum += static_cast<double>(
				        m->weights[(uint64_t{ s } * m->streams + f) * m->codewords +
				                   c]);
			worst = std::max(worst, std::abs(std::log(sum)));
		}
	EXPECT_LT(worst, 0.15);
}

TEST(MixtureWeights, WritesSphinxtrainsBinaryLayout)
{
	test::TempDir dir;
	MixtureWeights m;
	m.senones = 2;
	m.streams = 1;
	m.codewords = 2;
	m.weights = { 0.25f, 0.75f, 0.5f, 0.5f };
	ASSERT_TRUE(writeMixtureWeights(dir / "mixture_weights", m));
	Result<std::string> bytes = readFile(dir / "mixture_weights");
	ASSERT_TRUE(bytes);
	ASSERT_EQ(bytes->rfind("s3\n", 0), 0u);
	const size_t end = bytes->find("endhdr\n");
	ASSERT_NE(end, std::string::npos);
	const size_t data = end + 7;
	EXPECT_EQ(data % 4, 0u) << "the binary part starts on a 4-byte boundary";
	ASSERT_EQ(bytes->size(), data + 5 * 4 + 4 * sizeof(float));
	uint32_t v[5];
	std::memcpy(v, bytes->data() + data, sizeof v);
	EXPECT_EQ(v[0], 0x11223344u);
	EXPECT_EQ(v[1], 2u);
	EXPECT_EQ(v[2], 1u);
	EXPECT_EQ(v[3], 2u);
	EXPECT_EQ(v[4], 4u);
	float w[4];
	std::memcpy(w, bytes->data() + data + sizeof v, sizeof w);
	EXPECT_EQ(w[1], 0.75f);
	EXPECT_EQ(w[2], 0.5f);

	m.weights.pop_back();
	EXPECT_FALSE(writeMixtureWeights(dir / "bad", m));
	EXPECT_FALSE(fs::exists(dir / "bad"));
}

// The phone error rate of `modelDir`'s recogniser over `takes`, against their
// true phones.
double phoneErrorRate(const Corpus &corpus, const std::vector<std::string> &takes,
                      const fs::path &modelDir)
{
	PhoneRecognizerOptions o;
	o.modelDir = modelDir;
	Result<std::unique_ptr<PhoneRecognizer>> r = PhoneRecognizer::create(o);
	EXPECT_TRUE(r) << r.error().message();
	if (!r)
		return 1;
	int edits = 0, phones = 0;
	for (const std::string &id : takes) {
		Result<AudioClip> audio = readWav(corpus.takeDir(id) / "audio.wav");
		Result<std::vector<Label>> truth = readHtkLabels(corpus.takeDir(id) / "phones.lab");
		EXPECT_TRUE(audio && truth);
		if (!audio || !truth)
			return 1;
		Result<std::vector<Label>> h =
		        recognisePhones(**r, audio->samples, audio->sampleRate, audio->channels);
		EXPECT_TRUE(h) << h.error().message();
		if (!h)
			return 1;
		BoundaryComparison c = compareBoundaries(*truth, *h);
		edits += c.edits;
		phones += c.truthPhones;
	}
	return phones ? static_cast<double>(edits) / phones : 1;
}

TEST(SpeakerAdaptation, TheAdaptedRecogniserHearsHeldOutTakesOfTheSpeakerBetter)
{
	if (!haveSphinxtrain())
		GTEST_SKIP() << "sphinxtrain, sphinxbase-utils or pocketsphinx absent "
		                "(scripts/install-deps.sh installs them)";
	Result<Corpus> corpus = Corpus::open(kCorpus);
	ASSERT_TRUE(corpus) << corpus.error().message();
	const std::vector<std::string> &all = corpus->info().takes;
	ASSERT_EQ(all.size(), 12u);
	const std::vector<std::string> training(all.begin(), all.begin() + 10);
	const std::vector<std::string> heldOut(all.begin() + 10, all.end());

	test::TempDir dir;
	SpeakerAdaptationOptions o;
	o.labelsName = "phones.lab"; // the fixture's true phones, as align would give
	Result<SpeakerAdaptation> a = adaptAcousticModel(*corpus, training, dir / "ear", o);
	ASSERT_TRUE(a) << a.error().message();
	EXPECT_EQ(a->takes, 10u);
	EXPECT_GE(a->takesAligned, 8u);
	EXPECT_GT(a->audioSeconds, 10.0);
	for (const char *file :
	     { "mdef", "means", "variances", "mixture_weights", "transition_matrices",
	       "feat.params", "noisedict", "adaptation.json" })
		EXPECT_TRUE(fs::is_regular_file(dir / "ear" / file)) << file;
	// Nothing left beside it: the scratch folder is gone.
	size_t entries = 0;
	for ([[maybe_unused]] const auto &e : fs::directory_iterator(dir.path()))
		++entries;
	EXPECT_EQ(entries, 1u);

	const double before = phoneErrorRate(*corpus, heldOut, kPocketsphinxModelDir);
	const double after = phoneErrorRate(*corpus, heldOut, dir / "ear");
	std::printf("held-out takes 11-12: phone error rate %.3f with Debian's model, %.3f "
	            "adapted to takes 1-10\n",
	            before, after);
	// Debian's model scores about 0.55 here; the adapted one must be clearly
	// better, not within noise of it.
	EXPECT_LT(after, before - 0.15);

	// Adapting again replaces the adapted model in place.
	Result<SpeakerAdaptation> again = adaptAcousticModel(
	        *corpus, std::vector<std::string>(training.begin(), training.begin() + 4),
	        dir / "ear", o);
	ASSERT_TRUE(again) << again.error().message();
	Result<std::string> meta = readFile(dir / "ear" / "adaptation.json");
	ASSERT_TRUE(meta);
	EXPECT_EQ(meta->find("s0005"), std::string::npos);
}

TEST(SpeakerAdaptation, RefusesBadInputNamingItAndTouchesNothing)
{
	if (!haveSphinxtrain())
		GTEST_SKIP() << "sphinxtrain, sphinxbase-utils or pocketsphinx absent";
	Result<Corpus> corpus = Corpus::open(kCorpus);
	ASSERT_TRUE(corpus);
	const std::vector<std::string> takes = { "s0001", "s0002" };
	test::TempDir dir;

	// A folder of something else is never replaced.
	fs::create_directories(dir / "mine");
	std::ofstream(dir / "mine" / "notes.txt") << "keep me\n";
	SpeakerAdaptationOptions o;
	o.labelsName = "phones.lab";
	Result<SpeakerAdaptation> a = adaptAcousticModel(*corpus, takes, dir / "mine", o);
	ASSERT_FALSE(a);
	EXPECT_NE(a.error().message().find("not an adapted acoustic model"), std::string::npos)
	        << a.error().message();
	EXPECT_TRUE(fs::exists(dir / "mine" / "notes.txt"));
	// Nor is one whose adaptation.json is someone else's.
	std::ofstream(dir / "mine" / "adaptation.json") << "{\"format\": \"my-notes\"}\n";
	a = adaptAcousticModel(*corpus, takes, dir / "mine", o);
	ASSERT_FALSE(a);
	EXPECT_TRUE(fs::exists(dir / "mine" / "notes.txt"));

	// Labels that are not there: NotFound, naming the file.
	o.labelsName = "aligned-nowhere.lab";
	a = adaptAcousticModel(*corpus, takes, dir / "ear", o);
	ASSERT_FALSE(a);
	EXPECT_EQ(a.error().code(), ErrorCode::NotFound);
	EXPECT_NE(a.error().message().find("aligned-nowhere.lab"), std::string::npos)
	        << a.error().message();

	// A missing tool is named with the package that has it.
	o.labelsName = "phones.lab";
	o.sphinxtrainDir = dir / "no-sphinxtrain";
	a = adaptAcousticModel(*corpus, takes, dir / "ear", o);
	ASSERT_FALSE(a);
	EXPECT_EQ(a.error().code(), ErrorCode::NotFound);
	EXPECT_NE(a.error().message().find("package sphinxtrain"), std::string::npos)
	        << a.error().message();

	// A tool that fails: Io naming its log, which is kept beside the model
	// (and nothing else is).
	fs::create_directories(dir / "broken");
	for (const char *tool : { "bw", "map_adapt" }) {
		std::ofstream(dir / "broken" / tool) << "#!/bin/sh\necho bw broke here\nexit 3\n";
		fs::permissions(dir / "broken" / tool, fs::perms::owner_all);
	}
	o.sphinxtrainDir = dir / "broken";
	a = adaptAcousticModel(*corpus, takes, dir / "ear", o);
	ASSERT_FALSE(a);
	EXPECT_EQ(a.error().code(), ErrorCode::Io);
	const fs::path log = dir.path() / "ear.sphinxtrain.log";
	EXPECT_NE(a.error().message().find(log.string()), std::string::npos) << a.error().message();
	Result<std::string> said = readFile(log);
	ASSERT_TRUE(said);
	EXPECT_NE(said->find("bw broke here"), std::string::npos);
	EXPECT_FALSE(fs::exists(dir / "ear"));
	fs::remove_all(dir / "broken");
	fs::remove(log);

	a = adaptAcousticModel(*corpus, {}, dir / "ear", SpeakerAdaptationOptions{});
	ASSERT_FALSE(a);
	EXPECT_EQ(a.error().code(), ErrorCode::InvalidArgument);

	// No model and no scratch folder was left by any of these.
	size_t entries = 0;
	for ([[maybe_unused]] const auto &e : fs::directory_iterator(dir.path()))
		++entries;
	EXPECT_EQ(entries, 1u) << "only mine/";
}

} // namespace
} // namespace th
