// The speech driver (live/speech_driver.h) on a committed fixture take's
// sound, with a small codebook of hand-made takes: the same sound gives the
// same frames however it is cut into blocks; a frame's time stamp is its
// instant on the audio's clock; a recogniser left far behind loses its oldest
// audio, says so, and keeps the audio's time; interrupt() ends a wait. Its
// threads run under ThreadSanitizer (label threads).

#include <chrono>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "live/speech_driver.h"
#include "platform/wav.h"
#include "synthesis_fixture.h"
#include "synthetic_face.h"
#include "temp_dir.h"

namespace th {
namespace {

const fs::path kTake = fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus" / "takes" / "s0002";

class SpeechDriverTest : public ::testing::Test
{
protected:
	static void SetUpTestSuite()
	{
		dir_ = new test::TempDir;
		const FaceModel &model = test::syntheticModel();
		const test::SyntheticTalker talker = test::SyntheticTalker::forModel(model);
		Result<Codebook> cb = test::buildCodebook(dir_->path() / "corpus", model, talker,
		                                          { test::labels("sil m aa p iy sil"),
		                                            test::labels("sil t iy s aa n sil"),
		                                            test::labels("sil w ah dh er sil") });
		ASSERT_TRUE(cb.ok()) << cb.error().message();
		codebook_ = new Codebook(std::move(*cb));
		Result<AudioClip> clip = readWav(kTake / "audio.wav");
		ASSERT_TRUE(clip.ok()) << clip.error().message();
		clip_ = new AudioClip(std::move(*clip));
	}
	static void TearDownTestSuite()
	{
		delete clip_;
		delete codebook_;
		delete dir_;
	}
	void SetUp() override
	{
		if (!fs::exists(PhoneRecognizerOptions{}.phoneLm))
			GTEST_SKIP() << "no pocketsphinx phone model";
	}

	struct Run {
		std::vector<DrivenFace> faces;
		double lostSeconds = 0;
	};

	// The clip fed in blocks of `blockFrames`, its first sample at
	// `startNs` on a media clock; every face taken as it comes.
	static Run drive(size_t blockFrames, const SpeechDriverOptions &options,
	                 int64_t startNs = 0)
	{
		Run run;
		Result<std::unique_ptr<SpeechDriver>> d =
		        SpeechDriver::create(*codebook_, test::syntheticModel(), options);
		EXPECT_TRUE(d.ok()) << d.error().message();
		if (!d.ok())
			return run;
		SpeechDriver &driver = **d;
		EXPECT_TRUE(driver.start({ clip_->sampleRate, clip_->channels }).ok());
		std::thread taker([&] {
			for (;;) {
				DrivenFace f;
				Result<bool> r = driver.next(f, 200);
				if (!r && r.error().code() == ErrorCode::Timeout)
					continue;
				EXPECT_TRUE(r.ok()) << r.error().message();
				if (!r || !*r)
					return;
				run.faces.push_back(f);
			}
		});
		const size_t n = clip_->frames();
		for (size_t at = 0; at < n; at += blockFrames) {
			AudioBlock b;
			const size_t m = std::min(blockFrames, n - at);
			b.samples.assign(clip_->samples.begin() + static_cast<std::ptrdiff_t>(at),
			                 clip_->samples.begin() +
			                         static_cast<std::ptrdiff_t>(at + m));
			b.firstFrame = static_cast<int64_t>(at);
			b.timestampNs = startNs + static_cast<int64_t>(at) * 1'000'000'000 /
			                                  clip_->sampleRate;
			b.clock = AudioClock::Media;
			driver.audio(b);
		}
		driver.audioEnded();
		taker.join();
		run.lostSeconds = driver.audioLostSeconds();
		return run;
	}

	static inline test::TempDir *dir_ = nullptr;
	static inline Codebook *codebook_ = nullptr;
	static inline AudioClip *clip_ = nullptr;
};

TEST_F(SpeechDriverTest, TheSameSoundGivesTheSameFramesHoweverItIsCut)
{
	ASSERT_EQ(clip_->channels, 1);
	SpeechDriverOptions o;
	o.lossless = true;
	const Run a = drive(static_cast<size_t>(clip_->sampleRate / 100), o); // 10 ms
	const Run b = drive(static_cast<size_t>(clip_->sampleRate * 37 / 1000), o);
	const double seconds = static_cast<double>(clip_->frames()) / clip_->sampleRate;
	const size_t frames = static_cast<size_t>(std::ceil(seconds * codebook_->fps() - 1e-9));
	ASSERT_EQ(a.faces.size(), frames);
	ASSERT_EQ(b.faces.size(), frames);
	for (size_t f = 0; f < frames; ++f) {
		EXPECT_EQ(a.faces[f].index, static_cast<int64_t>(f));
		EXPECT_EQ(a.faces[f].bs, b.faces[f].bs) << "frame " << f;
		EXPECT_EQ(a.faces[f].ba, b.faces[f].ba) << "frame " << f;
	}
	EXPECT_EQ(a.lostSeconds, 0);
	// The mouth moves: the frames are not all one.
	double spread = 0;
	for (const DrivenFace &f : a.faces)
		spread = std::max(spread, (f.bs - a.faces.front().bs).norm());
	EXPECT_GT(spread, 0.1);
}

TEST_F(SpeechDriverTest, AFramesTimeStampIsItsInstantOnTheAudiosClock)
{
	SpeechDriverOptions o;
	o.lossless = true;
	const int64_t start = 5'000'000'000;
	const Run r = drive(static_cast<size_t>(clip_->sampleRate / 100), o, start);
	ASSERT_FALSE(r.faces.empty());
	const int64_t sampleNs = 1'000'000'000 / clip_->sampleRate + 1;
	for (const DrivenFace &f : r.faces) {
		EXPECT_NEAR(static_cast<double>(f.timestampNs),
		            static_cast<double>(start + f.index * 40'000'000),
		            static_cast<double>(sampleNs))
		        << "frame " << f.index;
		EXPECT_DOUBLE_EQ(f.seconds, static_cast<double>(f.index) / 25);
	}
}

TEST_F(SpeechDriverTest, ARecogniserFarBehindLosesItsOldestAudioAndKeepsTheAudiosTime)
{
	SpeechDriverOptions o;
	o.ringSeconds = 0.05; // far less than the clip, given at once
	const Run r = drive(clip_->frames(), o);
	EXPECT_GT(r.lostSeconds, 0.5);
	// Silence stood in for what was lost: a frame for every 40 ms still.
	const double seconds = static_cast<double>(clip_->frames()) / clip_->sampleRate;
	EXPECT_EQ(r.faces.size(), static_cast<size_t>(std::ceil(seconds * 25 - 1e-9)));
}

TEST_F(SpeechDriverTest, InterruptEndsAWaitAndBadOptionsAreRefused)
{
	Result<std::unique_ptr<SpeechDriver>> d =
	        SpeechDriver::create(*codebook_, test::syntheticModel(), {});
	ASSERT_TRUE(d.ok()) << d.error().message();
	ASSERT_TRUE((*d)->start({ 16000, 1 }).ok());
	std::thread stopper([&] {
		std::this_thread::sleep_for(std::chrono::milliseconds(50));
		(*d)->interrupt();
	});
	DrivenFace f;
	const auto t0 = std::chrono::steady_clock::now();
	Result<bool> r = (*d)->next(f, 10'000);
	stopper.join();
	ASSERT_TRUE(r.ok());
	EXPECT_FALSE(*r);
	EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));

	SpeechDriverOptions bad;
	bad.frameQueue = 0;
	EXPECT_FALSE(SpeechDriver::create(*codebook_, test::syntheticModel(), bad).ok());
}

} // namespace
} // namespace th
