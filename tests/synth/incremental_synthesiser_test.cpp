#include <cstdio>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "synth/incremental_synthesiser.h"
#include "synth/synthesiser.h"
#include "synthesis_fixture.h"
#include "synthetic_face.h"
#include "temp_dir.h"

namespace th {
namespace {

using enum Phone;

std::vector<std::vector<Label>> takes()
{
	return {
		test::labels("sil m aa p iy sil"),  test::labels("sil p iy t aa m iy sil"),
		test::labels("sil b aa t iy sil"),  test::labels("sil t iy m aa b sil"),
		test::labels("sil f iy sh aa sil"), test::labels("sil sh iy f aa p sil"),
	};
}

// The labels a perfect recogniser would have after `heard` seconds: those
// that started, the last one ending at the audio.
std::vector<Label> heardSoFar(const std::vector<Label> &all, double heard)
{
	std::vector<Label> out;
	const int64_t h = static_cast<int64_t>(std::llround(heard * kHtkUnitsPerSecond));
	for (const Label &l : all) {
		if (l.start >= h)
			break;
		out.push_back(l);
		out.back().end = std::min(l.end, h);
	}
	return out;
}

class IncrementalSynthesiserTest : public ::testing::Test
{
protected:
	static void SetUpTestSuite()
	{
		dir_ = new test::TempDir;
		const FaceModel &model = test::syntheticModel();
		talker_ = new test::SyntheticTalker(test::SyntheticTalker::forModel(model));
		Result<Codebook> cb =
		        test::buildCodebook(dir_->path() / "corpus", model, *talker_, takes());
		ASSERT_TRUE(cb.ok()) << cb.error().message();
		codebook_ = new Codebook(std::move(*cb));
	}
	static void TearDownTestSuite()
	{
		delete codebook_;
		delete talker_;
		delete dir_;
	}

	// Runs an utterance of `duration` seconds through `s` in steps of 10 ms of
	// audio, the hypothesis after each step from `hypothesis`, and `final` at
	// the end: every emitted frame, in order. Checks that each frame is
	// emitted once, in order, and no earlier than lag after its time.
	static Eigen::MatrixXd run(IncrementalSynthesiser &s, double duration,
	                           const std::function<std::vector<Label>(double)> &hypothesis,
	                           const std::vector<Label> &final)
	{
		s.reset();
		std::vector<Eigen::RowVectorXd> rows;
		auto collect = [&](double heard, bool atEnd) {
			if (s.emittedCount() > 0) {
				EXPECT_EQ(s.firstEmitted(), static_cast<int64_t>(rows.size()));
			}
			for (int64_t i = 0; i < s.emittedCount(); ++i) {
				const int64_t f = s.firstEmitted() + i;
				if (!atEnd) {
					EXPECT_LE(static_cast<double>(f) / s.fps(),
					          heard - s.options().lagSeconds + 1e-9);
				}
				const std::span<const double> p = s.emittedFrame(i);
				rows.push_back(Eigen::Map<const Eigen::RowVectorXd>(
				        p.data(), static_cast<Eigen::Index>(p.size())));
			}
		};
		// The last step of audio is the end: finish() takes it.
		const int steps = static_cast<int>(std::lround(duration / 0.01));
		for (int k = 1; k < steps; ++k) {
			const double heard = k * 0.01;
			Status st = s.update(hypothesis(heard), heard);
			EXPECT_TRUE(st.ok()) << st.error().message();
			collect(heard, false);
		}
		Status st = s.finish(final, duration);
		EXPECT_TRUE(st.ok()) << st.error().message();
		collect(duration, true);
		Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), s.dims());
		for (size_t i = 0; i < rows.size(); ++i)
			out.row(static_cast<Eigen::Index>(i)) = rows[i];
		return out;
	}

	static Eigen::MatrixXd offline(const SynthesisOptions &o, const std::vector<Label> &l)
	{
		Result<Synthesiser> syn = Synthesiser::create(*codebook_, o);
		EXPECT_TRUE(syn.ok());
		Result<Synthesis> s = syn->synthesise(l);
		EXPECT_TRUE(s.ok());
		return s->params;
	}

	static IncrementalSynthesiser make(double lag, double history = 0.5)
	{
		IncrementalSynthesisOptions o;
		o.lagSeconds = lag;
		o.historySeconds = history;
		Result<IncrementalSynthesiser> s = IncrementalSynthesiser::create(*codebook_, o);
		EXPECT_TRUE(s.ok()) << s.error().message();
		return std::move(*s);
	}

	static test::TempDir *dir_;
	static test::SyntheticTalker *talker_;
	static Codebook *codebook_;
};
test::TempDir *IncrementalSynthesiserTest::dir_ = nullptr;
test::SyntheticTalker *IncrementalSynthesiserTest::talker_ = nullptr;
Codebook *IncrementalSynthesiserTest::codebook_ = nullptr;

const std::vector<Label> kUtterance = test::labels({ { "sil", 0.24 },
                                                     { "m", 0.16 },
                                                     { "aa", 0.28 },
                                                     { "p", 0.12 },
                                                     { "iy", 0.2 },
                                                     { "t", 0.12 },
                                                     { "aa", 0.24 },
                                                     { "m", 0.16 },
                                                     { "iy", 0.2 },
                                                     { "sil", 0.28 } }); // 2 s

TEST_F(IncrementalSynthesiserTest, KnownPhonesGiveTheOfflineSynthesisFrameForFrame)
{
	// Phones known ahead of the audio (text): the look-ahead sees all the
	// context there is, and only the spline's window differs from offline.
	IncrementalSynthesiser s = make(0.25);
	const Eigen::MatrixXd got = run(
	        s, 2.0, [](double) { return kUtterance; }, kUtterance);
	const Eigen::MatrixXd want = offline(s.options().synthesis, kUtterance);
	ASSERT_EQ(got.rows(), want.rows());
	ASSERT_EQ(got.rows(), 50);
	const double scale = want.cwiseAbs().maxCoeff();
	// The window's two free ends, 0.5 s either side of a frame, reach it
	// damped by about e^(-500/45): well under 1e-4 of the signal.
	const double worst = (got - want).cwiseAbs().maxCoeff();
	std::printf("phones known ahead, lag 0.25 s: frames differ from offline by %.2e at most "
	            "(the signal %.2f)\n",
	            worst, scale);
	EXPECT_LT(worst, 1e-4 * scale);
	EXPECT_EQ(s.stats().framesEmitted, 50u);
	EXPECT_EQ(s.stats().reselections, 0u); // the same context every time
}

TEST_F(IncrementalSynthesiserTest, ALongerLagComesNearerTheOfflineSynthesis)
{
	// A perfect recogniser: each phone known from its start, its end and its
	// right neighbour only once heard.
	auto error = [&](double lag) {
		IncrementalSynthesiser s = make(lag);
		const Eigen::MatrixXd got = run(
		        s, 2.0, [](double h) { return heardSoFar(kUtterance, h); }, kUtterance);
		const Eigen::MatrixXd want = offline(s.options().synthesis, kUtterance);
		EXPECT_EQ(got.rows(), want.rows());
		return std::sqrt((got - want).squaredNorm() / static_cast<double>(got.size()));
	};
	const double e0 = error(0), e100 = error(0.1), e500 = error(0.5);
	std::printf("phones known as heard: rms difference from offline at lag 0 / 0.1 / 0.5 s: "
	            "%.4f / %.4f / %.2e\n",
	            e0, e100, e500);
	EXPECT_GT(e0, e100);
	EXPECT_GT(e100, e500);
	// At half a second every phone of 0.28 s or less is heard whole, with its
	// right neighbour, before its frames are emitted: the offline frames, to
	// the spline's window edges.
	const Eigen::MatrixXd want = offline(SynthesisOptions{}, kUtterance);
	EXPECT_LT(e500, 1e-4 * want.cwiseAbs().maxCoeff());
}

TEST_F(IncrementalSynthesiserTest, AFrozenPhoneIsNeverRedecidedAndTheLookAheadIs)
{
	IncrementalSynthesiser s = make(0.25);
	// sil m aa p ...: after 1.0 s of audio, frames to 0.72 s (frame 18) are
	// out and the phones that ended by then (sil, m, aa) are frozen.
	const std::vector<Label> first = heardSoFar(kUtterance, 1.0);
	ASSERT_TRUE(s.update(first, 1.0).ok());
	ASSERT_EQ(s.framesEmitted(), 19); // frames 0..18, 18 / 25 = 0.72 <= 0.75
	size_t frozen = 0;
	for (const IncrementalSynthesiser::PlannedPhone &p : s.plan())
		frozen += p.frozen;
	ASSERT_EQ(frozen, 3u);
	EXPECT_EQ(s.plan()[1].target.phone, M);
	const std::vector<UnitChoice> mUnits = s.plan()[1].units;

	// The recogniser changes its mind about m (behind the emitted frames):
	// ignored. And about the phone being heard (iy -> uw, in the look-ahead):
	// taken.
	std::vector<Label> revised = heardSoFar(kUtterance, 1.04);
	revised[1].name = "n";
	revised.back().name = "uw";
	ASSERT_TRUE(s.update(revised, 1.04).ok());
	ASSERT_GE(s.plan().size(), 5u);
	EXPECT_EQ(s.plan()[1].target.phone, M);
	ASSERT_EQ(s.plan()[1].units.size(), mUnits.size());
	for (size_t i = 0; i < mUnits.size(); ++i)
		EXPECT_EQ(s.plan()[1].units[i].segment, mUnits[i].segment);
	EXPECT_EQ(s.plan().back().target.phone, Uw);
	EXPECT_FALSE(s.plan().back().frozen);
	// p, still in the look-ahead, is chosen again with uw to its right.
	EXPECT_EQ(s.plan()[3].target.phone, P);
	EXPECT_FALSE(s.plan()[3].frozen);
}

TEST_F(IncrementalSynthesiserTest, FramesComeOutLagBehindTheAudioAndAllAtTheEnd)
{
	IncrementalSynthesiser s = make(0.1);
	ASSERT_TRUE(s.update(heardSoFar(kUtterance, 0.05), 0.05).ok());
	EXPECT_EQ(s.emittedCount(), 0); // nothing is 0.1 s old yet
	ASSERT_TRUE(s.update(heardSoFar(kUtterance, 0.1), 0.1).ok());
	EXPECT_EQ(s.emittedCount(), 1); // frame 0
	ASSERT_TRUE(s.update(heardSoFar(kUtterance, 0.5), 0.5).ok());
	EXPECT_EQ(s.firstEmitted(), 1);
	EXPECT_EQ(s.emittedCount(), 10); // frames 1..10 (0.4 s)
	ASSERT_TRUE(s.finish(kUtterance, 2.0).ok());
	EXPECT_EQ(s.firstEmitted(), 11);
	EXPECT_EQ(s.emittedCount(), 39); // to frame 49, the last before 2.0 s
	EXPECT_EQ(s.framesEmitted(), 50);
	// Memory is bounded: the phones long behind the window are forgotten.
	EXPECT_LE(s.plan().size(), kUtterance.size());
}

TEST_F(IncrementalSynthesiserTest, ForgetsOldPhonesOnALongStream)
{
	IncrementalSynthesiser s = make(0.25);
	// A minute of alternating phones, 0.1 s each.
	std::vector<Label> all;
	const char *names[] = { "m", "aa", "p", "iy" };
	for (int i = 0; i < 600; ++i)
		all.push_back({ i * kHtkUnitsPerSecond / 10, (i + 1) * kHtkUnitsPerSecond / 10,
		                names[i % 4] });
	for (int k = 1; k <= 6000; k += 4) {
		const double heard = k * 0.01;
		ASSERT_TRUE(s.update(heardSoFar(all, heard), heard).ok());
		ASSERT_LT(s.plan().size(), 20u) << "at " << heard << " s";
	}
	EXPECT_GT(s.framesEmitted(), 1400);
}

TEST_F(IncrementalSynthesiserTest, RejectsBadHypothesesAndTimeGoingBack)
{
	IncrementalSynthesiser s = make(0.25);
	std::vector<Label> bad = heardSoFar(kUtterance, 0.5);
	bad[1].name = "xx";
	Status e = s.update(bad, 0.5);
	ASSERT_FALSE(e.ok());
	EXPECT_NE(e.error().message().find("'xx'"), std::string::npos) << e.error().message();
	ASSERT_TRUE(s.update(heardSoFar(kUtterance, 0.5), 0.5).ok());
	Status back = s.update(heardSoFar(kUtterance, 0.4), 0.4);
	ASSERT_FALSE(back.ok());
	EXPECT_NE(back.error().message().find("0.4"), std::string::npos);
	IncrementalSynthesisOptions o;
	o.lagSeconds = -0.1;
	EXPECT_FALSE(IncrementalSynthesiser::create(*codebook_, o).ok());
	o.lagSeconds = 0.1;
	o.synthesis.units = 0;
	EXPECT_FALSE(IncrementalSynthesiser::create(*codebook_, o).ok());
}

} // namespace
} // namespace th
