// The text drive (live/spoken_text.h, live/text_driver.h) with a small
// codebook of hand-made takes: the voice speaks each line a lead after it
// takes it up, silence between, and ends a lead after the last; the driver's
// frames are the offline synthesis of the phones spoken, whatever the audio
// blocks were, stamped with their instants on the audio's clock; bad lines and
// options are refused, and interrupt() ends a wait. Its threads run under
// ThreadSanitizer (label threads).

#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "live/spoken_text.h"
#include "live/text_driver.h"
#include "synth/synthesiser.h"
#include "synthesis_fixture.h"
#include "synthetic_face.h"
#include "temp_dir.h"

namespace th {
namespace {

const std::vector<std::string> kLines = { "Maybe a map.", "Tea and soup, then." };

class TextDriverTest : public ::testing::Test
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
	}
	static void TearDownTestSuite()
	{
		delete codebook_;
		delete dir_;
	}

	static std::shared_ptr<SpokenText> voice(double lead, bool paced = false)
	{
		SpokenTextOptions o;
		o.leadSeconds = lead;
		o.paced = paced;
		Result<std::shared_ptr<SpokenText>> v = SpokenText::create(o);
		EXPECT_TRUE(v.ok()) << v.error().message();
		return v.ok() ? *v : nullptr;
	}

	// The whole stream of `v`, read in blocks of `blockFrames`.
	static std::vector<AudioBlock> readAll(AudioSource &source, size_t blockFrames)
	{
		std::vector<AudioBlock> blocks;
		for (;;) {
			AudioBlock b;
			Result<bool> r = source.read(b, blockFrames);
			EXPECT_TRUE(r.ok()) << r.error().message();
			if (!r || !*r)
				return blocks;
			blocks.push_back(std::move(b));
		}
	}

	struct Run {
		std::vector<DrivenFace> faces;
		std::vector<SpokenLine> lines;
		int64_t streamFrames = 0;
		int sampleRate = 0;
	};

	// kLines spoken (unpaced) and driven, the stream cut into blocks of
	// `blockFrames`, its first sample at `startNs` on a media clock.
	static Run drive(size_t blockFrames, double lag, int64_t startNs = 0)
	{
		Run run;
		std::shared_ptr<SpokenText> v = voice(lag);
		if (!v)
			return run;
		std::unique_ptr<AudioSource> source = v->audioSource();
		EXPECT_TRUE(source);
		TextDriverOptions o;
		o.synthesis.lagSeconds = lag;
		// The voice may not run more than half a second ahead of the frames.
		o.lossless = true;
		o.maxAheadSeconds = 0.5;
		Result<std::unique_ptr<TextDriver>> d =
		        TextDriver::create(*codebook_, test::syntheticModel(), v, o);
		EXPECT_TRUE(d.ok()) << d.error().message();
		if (!d.ok() || !source)
			return run;
		TextDriver &driver = **d;
		run.sampleRate = source->format().sampleRate;
		EXPECT_TRUE(driver.start(source->format()).ok());
		// As the pipeline's audio thread: every block to the driver.
		std::thread audio([&] {
			for (;;) {
				AudioBlock b;
				Result<bool> r = source->read(b, blockFrames);
				EXPECT_TRUE(r.ok()) << r.error().message();
				if (!r || !*r)
					break;
				run.streamFrames =
				        b.firstFrame + static_cast<int64_t>(b.samples.size());
				b.timestampNs += startNs;
				driver.audio(b);
			}
			driver.audioEnded();
		});
		// The lines come while the stream runs.
		for (const std::string &line : kLines)
			EXPECT_TRUE(v->say(line).ok());
		v->close();
		for (;;) {
			DrivenFace f;
			Result<bool> r = driver.next(f, 200);
			if (!r && r.error().code() == ErrorCode::Timeout)
				continue;
			EXPECT_TRUE(r.ok()) << r.error().message();
			if (!r || !*r)
				break;
			run.faces.push_back(f);
		}
		audio.join();
		// The driver has made the voice forget the lines it is past: they
		// come from the same lines spoken again, alone (the same stream).
		std::shared_ptr<SpokenText> alone = voice(lag);
		for (const std::string &line : kLines)
			EXPECT_TRUE(alone->say(line).ok());
		alone->close();
		std::unique_ptr<AudioSource> s = alone->audioSource();
		int64_t frames = 0;
		for (const AudioBlock &b : readAll(*s, 4096))
			frames += static_cast<int64_t>(b.samples.size());
		EXPECT_EQ(frames, run.streamFrames);
		run.lines.resize(alone->linesBetween(0, INT64_MAX, run.lines, true));
		return run;
	}

	// The stream's phones: silence, each line's phones where it sounds,
	// silence to the end; a run of one phone as one (a line's trailing
	// silence, the lead and the next line's leading silence are one pause),
	// as the incremental synthesiser takes it.
	static std::vector<Label> streamLabels(const Run &run)
	{
		std::vector<Label> out;
		int64_t at = 0;
		auto units = [&](int64_t frame) {
			return static_cast<int64_t>(
			        std::llround(static_cast<double>(frame) * 1e7 / run.sampleRate));
		};
		for (const SpokenLine &l : run.lines) {
			const int64_t offset = units(l.startFrame);
			if (offset > at)
				out.push_back({ at, offset, "sil" });
			for (const Label &p : l.phones)
				out.push_back({ offset + p.start, offset + p.end, p.name });
			at = out.back().end;
		}
		if (units(run.streamFrames) > at)
			out.push_back({ at, units(run.streamFrames), "sil" });
		std::vector<Label> merged;
		for (const Label &l : out)
			if (!merged.empty() && merged.back().name == l.name)
				merged.back().end = l.end;
			else
				merged.push_back(l);
		return merged;
	}

	static inline test::TempDir *dir_ = nullptr;
	static inline Codebook *codebook_ = nullptr;
};

TEST_F(TextDriverTest, TheVoiceSpeaksEachLineALeadAfterTheLastAndThenEnds)
{
	const double lead = 0.3;
	std::shared_ptr<SpokenText> v = voice(lead);
	ASSERT_TRUE(v);
	for (const std::string &line : kLines)
		ASSERT_TRUE(v->say(line).ok());
	v->close();
	std::unique_ptr<AudioSource> source = v->audioSource();
	ASSERT_TRUE(source);
	EXPECT_FALSE(v->audioSource()); // one stream
	EXPECT_EQ(source->format().channels, 1);
	const int rate = source->format().sampleRate;
	ASSERT_EQ(rate, v->sampleRate());
	const std::vector<AudioBlock> blocks = readAll(*source, 441);
	std::vector<int16_t> stream;
	for (const AudioBlock &b : blocks) {
		EXPECT_EQ(b.firstFrame, static_cast<int64_t>(stream.size()));
		EXPECT_EQ(b.timestampNs,
		          std::llround(static_cast<double>(b.firstFrame) * 1e9 / rate));
		stream.insert(stream.end(), b.samples.begin(), b.samples.end());
	}
	std::vector<SpokenLine> lines;
	lines.resize(v->linesBetween(0, INT64_MAX, lines, true));
	ASSERT_EQ(lines.size(), kLines.size());
	const int64_t leadFrames = std::llround(lead * rate);
	Result<std::unique_ptr<EspeakTts>> tts = EspeakTts::create();
	ASSERT_TRUE(tts.ok());
	int64_t expectedStart = leadFrames;
	for (size_t i = 0; i < lines.size(); ++i) {
		EXPECT_EQ(lines[i].text, kLines[i]);
		EXPECT_EQ(lines[i].startFrame, expectedStart) << "line " << i;
		// The line's sound, as espeak-ng speaks it alone, where the line says.
		Result<Utterance> u = (*tts)->speak(kLines[i]);
		ASSERT_TRUE(u.ok());
		ASSERT_EQ(lines[i].frames, static_cast<int64_t>(u->audio.size()));
		ASSERT_LE(lines[i].startFrame + lines[i].frames,
		          static_cast<int64_t>(stream.size()));
		EXPECT_TRUE(std::equal(u->audio.begin(), u->audio.end(),
		                       stream.begin() + lines[i].startFrame))
		        << "line " << i;
		ASSERT_EQ(lines[i].phones.size(), u->phones.size());
		// Silence in the lead before it.
		for (int64_t f = lines[i].startFrame - leadFrames; f < lines[i].startFrame; ++f)
			ASSERT_EQ(stream[static_cast<size_t>(f)], 0) << "sample " << f;
		expectedStart = lines[i].startFrame + lines[i].frames + leadFrames;
	}
	// A lead of silence after the last line, then the end.
	EXPECT_EQ(static_cast<int64_t>(stream.size()), expectedStart);
	// Forgotten once the asker is past them.
	lines.resize(
	        v->linesBetween(lines[0].startFrame + lines[0].frames, INT64_MAX, lines, true));
	ASSERT_EQ(lines.size(), 1u);
	EXPECT_EQ(lines[0].text, kLines[1]);
}

TEST_F(TextDriverTest, BadLinesAndOptionsAreRefused)
{
	std::shared_ptr<SpokenText> v = voice(0.3);
	ASSERT_TRUE(v);
	EXPECT_EQ(v->say("   ").error().code(), ErrorCode::InvalidArgument);
	EXPECT_EQ(v->say(std::string(5000, 'a')).error().code(), ErrorCode::InvalidArgument);
	EXPECT_EQ(v->say(std::string("a\0b", 3)).error().code(), ErrorCode::InvalidArgument);
	EXPECT_EQ(v->queued(), 0u);
	ASSERT_TRUE(v->say("Hello.").ok());
	EXPECT_EQ(v->queued(), 1u);
	v->close();
	EXPECT_EQ(v->say("Too late.").error().code(), ErrorCode::InvalidArgument);

	// A voice holds at most maxQueuedLines lines: the next is to be said
	// again later (Transient), not lost.
	SpokenTextOptions few;
	few.maxQueuedLines = 2;
	Result<std::shared_ptr<SpokenText>> small = SpokenText::create(few);
	ASSERT_TRUE(small.ok());
	ASSERT_TRUE((*small)->say("One.").ok());
	ASSERT_TRUE((*small)->say("Two.").ok());
	EXPECT_EQ((*small)->say("Three.").error().code(), ErrorCode::Transient);
	EXPECT_EQ((*small)->queued(), 2u);

	SpokenTextOptions bad;
	bad.leadSeconds = -1;
	EXPECT_FALSE(SpokenText::create(bad).ok());
	bad = {};
	bad.voice = "xx-nonesuch";
	EXPECT_FALSE(SpokenText::create(bad).ok());

	// A look-ahead longer than the voice's lead would depend on typing speed.
	TextDriverOptions o;
	o.synthesis.lagSeconds = 0.5;
	Result<std::unique_ptr<TextDriver>> d =
	        TextDriver::create(*codebook_, test::syntheticModel(), voice(0.3), o);
	ASSERT_FALSE(d.ok());
	EXPECT_NE(d.error().message().find("lead"), std::string::npos) << d.error().message();
	o.synthesis.lagSeconds = 0.3;
	d = TextDriver::create(*codebook_, test::syntheticModel(), voice(0.3), o);
	ASSERT_TRUE(d.ok()) << d.error().message();
	EXPECT_FALSE((*d)->start({ 16000, 1 }).ok()); // not the voice's rate
}

TEST_F(TextDriverTest, TheFramesAreTheOfflineSynthesisOfThePhonesSpoken)
{
	const double lag = 0.3;
	const double kLineEnd = 0.2;
	const Run a = drive(221, lag); // 10 ms at 22050 Hz
	const Run b = drive(816, lag); // 37 ms
	ASSERT_EQ(a.lines.size(), kLines.size());
	ASSERT_GT(a.sampleRate, 0);
	// A frame for every 40 ms of the stream, the same however it was cut.
	const double seconds = static_cast<double>(a.streamFrames) / a.sampleRate;
	const size_t frames = static_cast<size_t>(std::ceil(seconds * 25 - 1e-9));
	ASSERT_EQ(a.faces.size(), frames);
	ASSERT_EQ(b.faces.size(), frames);
	for (size_t f = 0; f < frames; ++f) {
		ASSERT_EQ(a.faces[f].index, static_cast<int64_t>(f));
		EXPECT_EQ(a.faces[f].bs, b.faces[f].bs) << "frame " << f;
		EXPECT_EQ(a.faces[f].ba, b.faces[f].ba) << "frame " << f;
	}

	// The offline synthesiser, given the whole stream's phones at once.
	Result<Synthesiser> syn = Synthesiser::create(*codebook_, SynthesisOptions{});
	ASSERT_TRUE(syn.ok());
	Result<Synthesis> want = syn->synthesise(streamLabels(a));
	ASSERT_TRUE(want.ok()) << want.error().message();
	ASSERT_EQ(want->frames(), frames);
	const double scale = want->params.cwiseAbs().maxCoeff();

	double worstSpoken = 0, worstLineEnd = 0, worst = 0;
	for (size_t f = 0; f < frames; ++f) {
		Eigen::VectorXd got(want->params.cols());
		got << a.faces[f].bs, a.faces[f].ba;
		const double d = (got - want->params.row(static_cast<Eigen::Index>(f)).transpose())
		                         .cwiseAbs()
		                         .maxCoeff();
		worst = std::max(worst, d);
		// From a line's first phone to the end of its last, silence aside.
		// The pause after a line lasts until the next line, which may not
		// have been typed yet, so while the look-ahead reaches into it its
		// end is not known; that pause's first frames, and through the
		// spline the last phone's (kLineEnd), may differ from what hindsight
		// makes. The stream's end is not known before it comes, either.
		const double t = static_cast<double>(f) / 25;
		for (const SpokenLine &l : a.lines) {
			const double start = static_cast<double>(l.startFrame) / a.sampleRate;
			double first = 1e9, last = -1e9;
			for (const Label &p : l.phones)
				if (p.name != "sil") {
					first = std::min(first, start + p.startSeconds());
					last = std::max(last, start + p.endSeconds());
				}
			if (t >= first && t < last - kLineEnd)
				worstSpoken = std::max(worstSpoken, d);
			else if (t >= first && t < last)
				worstLineEnd = std::max(worstLineEnd, d);
		}
	}
	std::printf("text drive, look-ahead %.0f ms: frames differ from the offline synthesis by "
	            "%.2e at most while a line's phones sound, %.2e in their last %.0f ms, "
	            "%.2e anywhere (the signal %.2f)\n",
	            lag * 1000, worstSpoken, worstLineEnd, kLineEnd * 1000, worst, scale);
	// While a line's phones sound, they and their right context have been
	// known for the look-ahead: the offline frames, to the spline's reach.
	EXPECT_LT(worstSpoken, 1e-3 * scale);
	// The mouth moves: the frames are not all one.
	double spread = 0;
	for (const DrivenFace &f : a.faces)
		spread = std::max(spread, (f.bs - a.faces.front().bs).norm());
	EXPECT_GT(spread, 0.1);
}

TEST_F(TextDriverTest, AFramesTimeStampIsItsInstantOnTheAudiosClock)
{
	const int64_t start = 5'000'000'000;
	const Run r = drive(221, 0.3, start);
	ASSERT_FALSE(r.faces.empty());
	const double sampleNs = 1e9 / r.sampleRate + 1;
	for (const DrivenFace &f : r.faces) {
		EXPECT_NEAR(static_cast<double>(f.timestampNs),
		            static_cast<double>(start + f.index * 40'000'000), sampleNs)
		        << "frame " << f.index;
		EXPECT_DOUBLE_EQ(f.seconds, static_cast<double>(f.index) / 25);
	}
}

TEST_F(TextDriverTest, APacedVoiceRunsAtItsRateAndInterruptEndsAWait)
{
	std::shared_ptr<SpokenText> v = voice(0.3, true);
	ASSERT_TRUE(v);
	std::unique_ptr<AudioSource> source = v->audioSource();
	ASSERT_TRUE(source);
	const int rate = source->format().sampleRate;
	// Silence while there is nothing to say, at the sample rate: 0.2 s of
	// it cannot come sooner than 0.2 s after the first block was asked for.
	const auto t0 = std::chrono::steady_clock::now();
	int64_t frames = 0;
	while (frames < rate / 5) {
		AudioBlock b;
		Result<bool> r = source->read(b, static_cast<size_t>(rate / 100));
		ASSERT_TRUE(r.ok() && *r);
		frames += static_cast<int64_t>(b.samples.size());
		for (int16_t s : b.samples)
			ASSERT_EQ(s, 0);
	}
	EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(195));

	// A read waiting for its pace ends when interrupted.
	std::thread stopper([&] {
		std::this_thread::sleep_for(std::chrono::milliseconds(20));
		source->interrupt();
	});
	AudioBlock b;
	Result<bool> r = source->read(b, static_cast<size_t>(rate) * 5); // 5 s ahead
	stopper.join();
	ASSERT_FALSE(r.ok());
	EXPECT_EQ(r.error().code(), ErrorCode::Timeout);

	// And a driver's wait for sound, too.
	TextDriverOptions o;
	o.synthesis.lagSeconds = 0.3;
	Result<std::unique_ptr<TextDriver>> d =
	        TextDriver::create(*codebook_, test::syntheticModel(), v, o);
	ASSERT_TRUE(d.ok()) << d.error().message();
	ASSERT_TRUE((*d)->start(source->format()).ok());
	std::thread stopper2([&] {
		std::this_thread::sleep_for(std::chrono::milliseconds(50));
		(*d)->interrupt();
	});
	DrivenFace f;
	const auto t1 = std::chrono::steady_clock::now();
	Result<bool> n = (*d)->next(f, 10'000);
	stopper2.join();
	ASSERT_TRUE(n.ok());
	EXPECT_FALSE(*n);
	EXPECT_LT(std::chrono::steady_clock::now() - t1, std::chrono::seconds(5));
}

} // namespace
} // namespace th
