#include <string_view>
#include <utility>

#include <gtest/gtest.h>
#include <sndfile.h>

#include "capture/corpus_check.h"
#include "platform/landmarks_csv.h"
#include "platform/wav.h"
#include "synthetic_take.h"

namespace th {
namespace {

using test::TempDir;

std::string describe(const std::vector<CheckFault> &faults)
{
	std::string s;
	for (const CheckFault &f : faults)
		s += f.file.string() + ": " + f.fault + "\n";
	return s;
}

// Exactly one fault, about `file`, saying `needle`.
void expectOneFault(const fs::path &corpus, const fs::path &file, const std::string &needle,
                    const CorpusCheckOptions &options = {})
{
	const std::vector<CheckFault> faults = checkCorpus(corpus, options);
	ASSERT_EQ(faults.size(), 1u) << describe(faults);
	EXPECT_EQ(faults[0].file, file) << describe(faults);
	EXPECT_NE(faults[0].fault.find(needle), std::string::npos) << describe(faults);
}

// Removes the line that starts with `prefix` from a text file.
void dropLine(const fs::path &file, const std::string &prefix)
{
	std::string text = test::readText(file);
	const size_t at = text.find("\n" + prefix);
	ASSERT_NE(at, std::string::npos) << prefix;
	text.erase(at + 1, text.find('\n', at + 1) - at);
	test::writeText(file, text);
}

class CorpusCheck : public ::testing::Test
{
protected:
	void SetUp() override
	{
		corpus_ = std::make_unique<Corpus>(test::makeSyntheticCorpus(dir_, {}, "t1"));
		test::writeSyntheticTake(*corpus_, "t2", {});
		take_ = corpus_->takeDir("t2");
	}

	TempDir dir_;
	std::unique_ptr<Corpus> corpus_;
	fs::path take_;
};

TEST_F(CorpusCheck, CleanCorpusHasNoFaults)
{
	const std::vector<CheckFault> faults = checkCorpus(corpus_->dir());
	EXPECT_TRUE(faults.empty()) << describe(faults);
}

TEST_F(CorpusCheck, TruncatedWav)
{
	const fs::path wav = take_ / "audio.wav";
	fs::resize_file(wav, fs::file_size(wav) - 100);
	expectOneFault(corpus_->dir(), wav, "truncated");
}

TEST_F(CorpusCheck, AudioLengthMustMatchTheFrames)
{
	const fs::path wav = take_ / "audio.wav";
	fs::remove(take_ / "phones.lab"); // labels would stick out of shorter audio
	AudioClip clip;
	clip.sampleRate = 8000;
	clip.channels = 1;
	clip.samples.assign(1600 - 161, 0); // 0.2 s less just over one frame (160 samples)
	ASSERT_TRUE(writeWav(wav, clip));
	expectOneFault(corpus_->dir(), wav, "more than one frame");
	clip.samples.assign(1600 - 159, 0); // within one frame: fine
	ASSERT_TRUE(writeWav(wav, clip));
	EXPECT_TRUE(checkCorpus(corpus_->dir()).empty());
	clip.sampleRate = 16000;
	clip.samples.assign(3200, 0);
	ASSERT_TRUE(writeWav(wav, clip));
	expectOneFault(corpus_->dir(), wav, "16000 Hz");
}

TEST_F(CorpusCheck, DroppedFramesCsvRow)
{
	dropLine(take_ / "frames.csv", "4,");
	expectOneFault(corpus_->dir(), take_ / "frames.csv", "frame 4 was expected");
}

TEST_F(CorpusCheck, FramesCsvShortByOneRow)
{
	dropLine(take_ / "frames.csv", "9,");
	expectOneFault(corpus_->dir(), take_ / "frames.csv", "9 rows");
}

TEST_F(CorpusCheck, DroppedLandmarksRow)
{
	dropLine(take_ / "landmarks.csv", "9,");
	expectOneFault(corpus_->dir(), take_ / "landmarks.csv", "9 rows");
}

TEST_F(CorpusCheck, GarbledTakeJson)
{
	test::writeText(take_ / "take.json", "{\"id\": \"t2\", \"frame_count\": ");
	expectOneFault(corpus_->dir(), take_ / "take.json", "not valid JSON");
	// Another take's take.json, copied into the wrong folder.
	fs::copy_file(corpus_->takeDir("t1") / "take.json", take_ / "take.json",
	              fs::copy_options::overwrite_existing);
	expectOneFault(corpus_->dir(), take_ / "take.json", "folder");
}

TEST_F(CorpusCheck, IncompleteFlag)
{
	std::string json = test::readText(take_ / "take.json");
	json.replace(json.find("\"complete\": true"), 16, "\"complete\": false");
	test::writeText(take_ / "take.json", json);
	expectOneFault(corpus_->dir(), take_ / "take.json", "complete");
}

TEST_F(CorpusCheck, MissingFiles)
{
	for (const char *name : { "video.avi", "audio.wav", "frames.csv", "transcript.txt" }) {
		const fs::path file = take_ / name;
		const fs::path aside = dir_ / name;
		fs::rename(file, aside);
		const std::vector<CheckFault> faults = checkCorpus(corpus_->dir());
		ASSERT_EQ(faults.size(), 1u) << name << "\n" << describe(faults);
		EXPECT_EQ(faults[0].file, file);
		EXPECT_TRUE(faults[0].fault.find("missing") != std::string::npos ||
		            faults[0].fault.find("no such file") != std::string::npos)
		        << describe(faults);
		fs::rename(aside, file);
	}
	fs::remove_all(take_);
	expectOneFault(corpus_->dir(), take_, "no folder");
}

TEST_F(CorpusCheck, VideoFramesAreCountedByDecoding)
{
	// Keep the AVI header (which still says 10 frames) but cut off the last frames.
	const fs::path video = take_ / "video.avi";
	const auto size = fs::file_size(video);
	fs::resize_file(video, size * 6 / 10);
	const std::vector<CheckFault> faults = checkCorpus(corpus_->dir());
	ASSERT_GE(faults.size(), 1u);
	bool found = false;
	for (const CheckFault &f : faults)
		found |= f.file == video && f.fault.find("frames decode") != std::string::npos;
	EXPECT_TRUE(found) << describe(faults);
	for (const CheckFault &f : faults)
		EXPECT_EQ(f.file, video) << describe(faults);
}

TEST_F(CorpusCheck, LabelPastTheEndOfTheAudio)
{
	ASSERT_TRUE(writeHtkLabels(take_ / "phones.lab",
	                           { { 0, 1'000'000, "sil" }, { 1'000'000, 2'500'000, "aa" } }));
	expectOneFault(corpus_->dir(), take_ / "phones.lab", "after the end of the audio");
}

TEST_F(CorpusCheck, LabelsMustBeContiguousAndOrdered)
{
	ASSERT_TRUE(writeHtkLabels(take_ / "phones.lab",
	                           { { 0, 1'000'000, "sil" }, { 1'200'000, 2'000'000, "aa" } }));
	expectOneFault(corpus_->dir(), take_ / "phones.lab", "gap");
	test::writeText(take_ / "phones.lab", "0 1000000 sil\n500000 2000000 aa\n");
	expectOneFault(corpus_->dir(), take_ / "phones.lab", "before the previous");
}

TEST_F(CorpusCheck, TranscriptMustMatch)
{
	test::writeText(take_ / "transcript.txt", "another sentence\n");
	expectOneFault(corpus_->dir(), take_ / "transcript.txt", "differs");
}

TEST_F(CorpusCheck, PartialAndUnregisteredTakesAreReported)
{
	{
		TakeInfo info;
		info.id = "t3";
		auto w = TakeWriter::begin(*corpus_, info);
		ASSERT_TRUE(w);
		ASSERT_TRUE((*w)->writeFrame(test::syntheticImage(0), 0));
	} // no commit
	expectOneFault(corpus_->dir(), corpus_->partialTakeDir("t3"), "partial take");
	fs::remove_all(corpus_->partialTakeDir("t3"));
	fs::create_directories(corpus_->takeDir("stray"));
	expectOneFault(corpus_->dir(), corpus_->takeDir("stray"), "not listed");
}

TEST_F(CorpusCheck, GarbledCorpusJson)
{
	test::writeText(corpus_->dir() / "corpus.json", "{ not json");
	expectOneFault(corpus_->dir(), corpus_->dir() / "corpus.json", "not valid JSON");
}

TEST_F(CorpusCheck, EveryFaultIsReported)
{
	// Faults in two takes and two files: all of them come back, each naming its file.
	dropLine(take_ / "landmarks.csv", "9,");
	test::writeText(corpus_->takeDir("t1") / "transcript.txt", "x\n");
	const std::vector<CheckFault> faults = checkCorpus(corpus_->dir());
	ASSERT_EQ(faults.size(), 2u) << describe(faults);
	EXPECT_EQ(faults[0].file, corpus_->takeDir("t1") / "transcript.txt");
	EXPECT_EQ(faults[1].file, take_ / "landmarks.csv");
}

TEST_F(CorpusCheck, EmptyOrUnknownPhoneLabels)
{
	CorpusCheckOptions options;
	options.knownPhone = [](std::string_view name) {
		return name == "sil" || name == "hh" || name == "ay";
	};
	EXPECT_TRUE(checkCorpus(corpus_->dir(), options).empty());
	const fs::path phones = take_ / "phones.lab";
	const std::string good = test::readText(phones);
	std::string bad = good;
	bad.replace(bad.find(" hh"), 3, " zz");
	test::writeText(phones, bad);
	expectOneFault(corpus_->dir(), phones, "label 2 is \"zz\", not a phone", options);
	// Without a phone set the names are not judged.
	EXPECT_TRUE(checkCorpus(corpus_->dir()).empty());
	test::writeText(phones, "");
	expectOneFault(corpus_->dir(), phones, "no labels");
	test::writeText(phones, "\n\n");
	expectOneFault(corpus_->dir(), phones, "no labels");
}

TEST_F(CorpusCheck, AudioThatIsNot16BitPcm)
{
	const fs::path wav = take_ / "audio.wav";
	Result<AudioClip> clip = readWav(wav);
	ASSERT_TRUE(clip);
	// The same sound as 8-bit, 24-bit and float samples (libsndfile writes them).
	for (const auto &[format, name] :
	     { std::pair{ SF_FORMAT_PCM_U8, "pcm_u8" }, std::pair{ SF_FORMAT_PCM_24, "pcm_s24" },
	       std::pair{ SF_FORMAT_FLOAT, "float" } }) {
		SF_INFO info{};
		info.samplerate = clip->sampleRate;
		info.channels = clip->channels;
		info.format = SF_FORMAT_WAV | format;
		SNDFILE *f = sf_open(wav.c_str(), SFM_WRITE, &info);
		ASSERT_NE(f, nullptr);
		sf_write_short(f, clip->samples.data(),
		               static_cast<sf_count_t>(clip->samples.size()));
		sf_close(f);
		expectOneFault(corpus_->dir(), wav, std::string("samples are ") + name);
	}
}

TEST_F(CorpusCheck, TrackerLandmarksOfFramesTheTakeDoesNotHave)
{
	const fs::path track = take_ / "track.csv";
	LandmarkTable t;
	t.numPoints = 2;
	for (int64_t f : { 0, 3, 12 }) { // the take has 10 frames
		t.frame.push_back(f);
		for (double v : { 1.0, 2.0, 3.0, 4.0 })
			t.xy.push_back(v);
		t.confidence.push_back(0.9);
	}
	ASSERT_TRUE(writeLandmarksCsv(track, t));
	expectOneFault(corpus_->dir(), track, "frame 12, past the take's 10 frames");
	std::string text = test::readText(track);
	test::writeText(track, text.substr(0, text.size() / 2));
	expectOneFault(corpus_->dir(), track, "columns");
}

TEST_F(CorpusCheck, TakeChecksOfOtherModulesRunOnEveryTake)
{
	CorpusCheckOptions options;
	std::vector<std::string> seen;
	options.takeChecks.push_back(
	        [&](const fs::path &dir, const TakeInfo &take, std::vector<CheckFault> &faults) {
		        seen.push_back(take.id);
		        if (take.id == "t2")
			        faults.push_back({ dir / "track.params", "made up" });
	        });
	expectOneFault(corpus_->dir(), take_ / "track.params", "made up", options);
	EXPECT_EQ(seen, (std::vector<std::string>{ "t1", "t2" }));
}

} // namespace
} // namespace th
