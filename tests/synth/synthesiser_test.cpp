#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "synth/smoothing_spline.h"
#include "synth/synthesis_baselines.h"
#include "synth/synthesised_face.h"
#include "synth/synthesiser.h"
#include "synthesis_fixture.h"
#include "synthetic_face.h"
#include "temp_dir.h"

// Replacing the global operator new and delete pairs malloc with free, which GCC
// cannot see through where it inlines them.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

// Counts operator new, to show that synthesis does not allocate per frame (Eigen
// allocates through malloc and is not counted; its buffers are sized per utterance).
namespace {
std::atomic<long> gNews{ 0 };
}
void *operator new(std::size_t n)
{
	gNews.fetch_add(1, std::memory_order_relaxed);
	if (void *p = std::malloc(n ? n : 1))
		return p;
	throw std::bad_alloc();
}
void operator delete(void *p) noexcept
{
	std::free(p);
}
void operator delete(void *p, std::size_t) noexcept
{
	std::free(p);
}

namespace th {
namespace {

using enum Phone;

// Every triphone of kSentence occurs in these takes (with sil at their ends), so
// the synthesiser can reproduce the talker exactly; kOther has contexts that are
// not in the codebook.
const char *const kSentence = "sil m aa p iy t aa m iy sil";
std::vector<std::vector<Label>> takes()
{
	return {
		test::labels("sil m aa p iy sil"),  test::labels("sil p iy t aa m iy sil"),
		test::labels("sil b aa t iy sil"),  test::labels("sil t iy m aa b sil"),
		test::labels("sil f iy sh aa sil"),
	};
}

class SynthesiserTest : public ::testing::Test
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

	// Largest error over the frames in the middle of their phones (relative
	// position 0.25 to 0.55), where the hand-made takes' curves are exact: the
	// talker jumps at phone boundaries, and the Hermite tangents of the frames
	// next to a jump see it.
	static double interiorError(const Synthesis &s, const std::vector<Label> &labels)
	{
		double worst = 0;
		for (const SynthesisedPhone &p : s.phones)
			for (int64_t f = p.frames.first; f < p.frames.last; ++f) {
				const double t = s.times[static_cast<size_t>(f)];
				const double u = (t - p.target.start) / p.target.duration();
				if (u < 0.25 || u > 0.55)
					continue;
				const Eigen::VectorXd want = talker_->value(labels, t);
				worst = std::max(
				        worst,
				        (s.params.row(f).transpose() - want).cwiseAbs().maxCoeff());
			}
		return worst;
	}

	static test::TempDir *dir_;
	static test::SyntheticTalker *talker_;
	static Codebook *codebook_;
};
test::TempDir *SynthesiserTest::dir_ = nullptr;
test::SyntheticTalker *SynthesiserTest::talker_ = nullptr;
Codebook *SynthesiserTest::codebook_ = nullptr;

TEST_F(SynthesiserTest, ReproducesTheTalkerFromExactTriphones)
{
	SynthesisOptions o;
	o.units = 1;
	o.smoothingHz = 0;
	Result<Synthesiser> syn = Synthesiser::create(*codebook_, o);
	ASSERT_TRUE(syn.ok()) << syn.error().message();
	// Durations unlike the codebook's (0.2 s): the time warp stretches and squeezes.
	const std::vector<Label> l = test::labels({ { "sil", 0.24 },
	                                            { "m", 0.32 },
	                                            { "aa", 0.4 },
	                                            { "p", 0.16 },
	                                            { "iy", 0.28 },
	                                            { "t", 0.2 },
	                                            { "aa", 0.36 },
	                                            { "m", 0.24 },
	                                            { "iy", 0.32 },
	                                            { "sil", 0.2 } });
	Result<Synthesis> s = syn->synthesise(l);
	ASSERT_TRUE(s.ok()) << s.error().message();
	EXPECT_EQ(s->frames(), 68u); // 2.72 s at 25 fps
	EXPECT_EQ(s->params.cols(), codebook_->dims());
	EXPECT_EQ(s->shapeParams, codebook_->shapeParams());
	EXPECT_DOUBLE_EQ(s->fps, test::kTestFps);
	EXPECT_DOUBLE_EQ(s->times[10], 0.4);
	ASSERT_EQ(s->phones.size(), l.size());
	for (const SynthesisedPhone &p : s->phones) {
		ASSERT_EQ(p.unitCount, 1u);
		EXPECT_NEAR(s->units[p.firstUnit].score, 1.0, 1e-12); // an exact triphone
		EXPECT_EQ(p.source, p.target.phone);
	}
	EXPECT_LT(interiorError(*s, l), 1e-9);
	// Phones tile the frames.
	EXPECT_EQ(s->phones.front().frames.first, 0);
	for (size_t k = 1; k < s->phones.size(); ++k)
		EXPECT_EQ(s->phones[k].frames.first, s->phones[k - 1].frames.last);
	EXPECT_EQ(s->phones.back().frames.last, 68);
}

TEST_F(SynthesiserTest, BlendsTheWarpedExamplesByTheirWeights)
{
	SynthesisOptions o;
	o.units = 3;
	o.smoothingHz = 0;
	Result<Synthesiser> syn = Synthesiser::create(*codebook_, o);
	ASSERT_TRUE(syn.ok());
	const std::vector<Label> l = test::labels("sil b aa p iy sil", 0.24);
	Result<Synthesis> s = syn->synthesise(l);
	ASSERT_TRUE(s.ok());
	std::vector<double> sample(static_cast<size_t>(codebook_->dims()));
	for (const SynthesisedPhone &p : s->phones) {
		double total = 0;
		for (uint32_t u = p.firstUnit; u < p.firstUnit + p.unitCount; ++u)
			total += s->units[u].weight;
		EXPECT_NEAR(total, 1.0, 1e-12);
		for (int64_t f = p.frames.first; f < p.frames.last; ++f) {
			const double t = s->times[static_cast<size_t>(f)];
			const double rel = (t - p.target.start) / p.target.duration();
			Eigen::VectorXd want = Eigen::VectorXd::Zero(codebook_->dims());
			for (uint32_t u = p.firstUnit; u < p.firstUnit + p.unitCount; ++u) {
				const PhoneSegment &seg = codebook_->segments()[static_cast<size_t>(
				        s->units[u].segment)];
				codebook_->trajectory(static_cast<size_t>(seg.take))
				        .evaluate(seg.start + rel * seg.duration(), sample);
				want += s->units[u].weight *
				        Eigen::Map<Eigen::VectorXd>(sample.data(),
				                                    codebook_->dims());
			}
			EXPECT_LT((s->params.row(f).transpose() - want).cwiseAbs().maxCoeff(),
			          1e-9);
		}
	}
	// aa after b and before p: three examples of aa, the best (b aa t) first.
	const SynthesisedPhone &aa = s->phones[2];
	EXPECT_EQ(aa.unitCount, 3u);
	EXPECT_GE(s->units[aa.firstUnit].score, s->units[aa.firstUnit + 1].score);
}

TEST_F(SynthesiserTest, SmoothsEveryParameterWithTheSpline)
{
	SynthesisOptions rough;
	rough.smoothingHz = 0;
	SynthesisOptions smooth = rough;
	smooth.smoothingHz = 4;
	smooth.samplesPerFrame = 1;
	smooth.closureWeight = 1;
	Result<Synthesiser> a = Synthesiser::create(*codebook_, rough);
	Result<Synthesiser> b = Synthesiser::create(*codebook_, smooth);
	ASSERT_TRUE(a.ok() && b.ok());
	const std::vector<Label> l = test::labels(kSentence);
	Result<Synthesis> sa = a->synthesise(l);
	Result<Synthesis> sb = b->synthesise(l);
	ASSERT_TRUE(sa.ok() && sb.ok());
	Result<SmoothingSpline> spline =
	        SmoothingSpline::create(static_cast<int>(sa->frames()), test::kTestFps, 4);
	ASSERT_TRUE(spline.ok());
	Eigen::MatrixXd expected = sa->params;
	spline->smoothColumns(expected);
	EXPECT_LT((sb->params - expected).cwiseAbs().maxCoeff(), 1e-12);
	// And it is smoother: less energy in the second differences.
	auto roughness = [](const Eigen::MatrixXd &m) {
		const Eigen::Index n = m.rows();
		return (m.middleRows(2, n - 2) - 2 * m.middleRows(1, n - 2) + m.topRows(n - 2))
		        .squaredNorm();
	};
	EXPECT_LT(roughness(sb->params), 0.5 * roughness(sa->params));
}

TEST_F(SynthesiserTest, FineSamplingIsTheFineRateSynthesisThinnedToTheFrames)
{
	SynthesisOptions fine;
	fine.samplesPerFrame = 4;
	fine.closureWeight = 10;
	SynthesisOptions fast = fine;
	fast.samplesPerFrame = 1;
	fast.fps = 4 * test::kTestFps;
	Result<Synthesiser> a = Synthesiser::create(*codebook_, fine);
	Result<Synthesiser> b = Synthesiser::create(*codebook_, fast);
	ASSERT_TRUE(a.ok() && b.ok());
	const std::vector<Label> l = test::labels("sil b aa p iy t aa m iy sil", 0.12);
	Synthesis sa, sb;
	ASSERT_TRUE(a->synthesise(l, sa).ok());
	ASSERT_TRUE(b->synthesise(l, sb, 4 * static_cast<int64_t>(sa.frames())).ok());
	EXPECT_EQ(sa.fps, test::kTestFps);
	for (Eigen::Index f = 0; f < static_cast<Eigen::Index>(sa.frames()); ++f)
		EXPECT_LT((sa.params.row(f) - sb.params.row(4 * f)).cwiseAbs().maxCoeff(), 1e-12)
		        << "frame " << f;
}

TEST_F(SynthesiserTest, APhoneShorterThanAFrameStillShapesTheTrajectory)
{
	// A /p/ of 20 ms between the frames at 0.40 and 0.44 s.
	const std::vector<Label> l = test::labels(
	        { { "sil", 0.2 }, { "aa", 0.21 }, { "p", 0.02 }, { "aa", 0.2 }, { "sil", 0.2 } });
	SynthesisOptions o;
	o.units = 1;
	o.samplesPerFrame = 1;
	Result<Synthesiser> once = Synthesiser::create(*codebook_, o);
	o.samplesPerFrame = 4;
	Result<Synthesiser> four = Synthesiser::create(*codebook_, o);
	ASSERT_TRUE(once.ok() && four.ok());
	Synthesis s1, s4;
	ASSERT_TRUE(once->synthesise(l, s1).ok());
	ASSERT_TRUE(four->synthesise(l, s4).ok());
	// No frame falls in the /p/: at one sample a frame its example never enters.
	EXPECT_EQ(s1.phones[2].frames.first, s1.phones[2].frames.last);
	const Eigen::VectorXd p = talker_->value(l, 0.42);
	double d1 = 0, d4 = 0;
	for (Eigen::Index f : { 10, 11 }) {
		d1 += (s1.params.row(f).transpose() - p).norm();
		d4 += (s4.params.row(f).transpose() - p).norm();
	}
	EXPECT_LT(d4, 0.9 * d1) << d4 << " vs " << d1;
}

TEST_F(SynthesiserTest, TheClosureWeightHoldsTheBilabialsAgainstTheSmoothing)
{
	SynthesisOptions o;
	o.smoothingHz = 0;
	Result<Synthesiser> rough = Synthesiser::create(*codebook_, o);
	o.smoothingHz = 4;
	o.closureWeight = 1;
	Result<Synthesiser> equal = Synthesiser::create(*codebook_, o);
	o.closureWeight = 10;
	Result<Synthesiser> held = Synthesiser::create(*codebook_, o);
	ASSERT_TRUE(rough.ok() && equal.ok() && held.ok());
	const std::vector<Label> l = test::labels(kSentence, 0.16);
	Synthesis r, e, h;
	ASSERT_TRUE(rough->synthesise(l, r).ok());
	ASSERT_TRUE(equal->synthesise(l, e).ok());
	ASSERT_TRUE(held->synthesise(l, h).ok());
	// How far the smoothing moved the frames of /m/ and /p/, and of the rest.
	double bilabialEqual = 0, bilabialHeld = 0, otherEqual = 0, otherHeld = 0;
	for (const SynthesisedPhone &p : r.phones)
		for (int64_t f = p.frames.first; f < p.frames.last; ++f) {
			const double de = (e.params.row(f) - r.params.row(f)).norm();
			const double dh = (h.params.row(f) - r.params.row(f)).norm();
			(isBilabial(p.target.phone) ? bilabialEqual : otherEqual) += de;
			(isBilabial(p.target.phone) ? bilabialHeld : otherHeld) += dh;
		}
	EXPECT_LT(bilabialHeld, 0.5 * bilabialEqual) << bilabialHeld << " vs " << bilabialEqual;
	// Elsewhere the curve is still smoothed.
	EXPECT_GT(otherHeld, 0.5 * otherEqual) << otherHeld << " vs " << otherEqual;
}

TEST_F(SynthesiserTest, DefaultsStayCloseToTheTalkerAndBeatThePhoneMean)
{
	Result<Synthesiser> syn = Synthesiser::create(*codebook_);
	ASSERT_TRUE(syn.ok());
	EXPECT_EQ(syn->fps(), test::kTestFps);
	const std::vector<Label> l = test::labels("sil b aa p iy t aa m iy sil", 0.24);
	Result<Synthesis> s = syn->synthesise(l);
	ASSERT_TRUE(s.ok());
	Result<PhoneMeanBaseline> mean = PhoneMeanBaseline::create(*codebook_);
	ASSERT_TRUE(mean.ok());
	Synthesis m;
	ASSERT_TRUE(mean->synthesise(l, m).ok());
	ASSERT_EQ(m.frames(), s->frames());
	Eigen::MatrixXd truth(s->frames(), codebook_->dims());
	for (size_t f = 0; f < s->frames(); ++f)
		truth.row(static_cast<Eigen::Index>(f)) =
		        talker_->value(l, s->times[f]).transpose();
	const double synthErr = (s->params - truth).norm();
	const double meanErr = (m.params - truth).norm();
	EXPECT_LT(synthErr, 0.7 * meanErr) << synthErr << " vs " << meanErr;
}

TEST_F(SynthesiserTest, SingleUnitBaselineIsTheBestExampleUnblendedAndUnsmoothed)
{
	SynthesisOptions o;
	o.units = 1;
	o.smoothingHz = 0;
	Result<Synthesiser> syn = Synthesiser::create(*codebook_, o);
	Result<SingleUnitBaseline> single = SingleUnitBaseline::create(*codebook_);
	ASSERT_TRUE(syn.ok() && single.ok());
	const std::vector<Label> l = test::labels("sil b aa m iy sil", 0.2);
	Synthesis a, b;
	ASSERT_TRUE(syn->synthesise(l, a).ok());
	ASSERT_TRUE(single->synthesise(l, b).ok());
	EXPECT_EQ(a.params, b.params);
}

TEST_F(SynthesiserTest, PhoneMeanBaselineFollowsEachPhonesMeanFivePoints)
{
	Result<PhoneMeanBaseline> mean = PhoneMeanBaseline::create(*codebook_);
	ASSERT_TRUE(mean.ok());
	// sh occurs once (sil f iy sh aa sil): its mean is that one observation.
	const std::vector<Label> l = test::labels("sh", 0.4);
	Synthesis s;
	ASSERT_TRUE(mean->synthesise(l, s).ok());
	ASSERT_EQ(s.frames(), 10u);
	// Its five samples: the take's curve at 0, 1/4, ... 4/4 of sh (0.6-0.8 s in t004).
	const Eigen::MatrixXd &m = mean->mean(Sh);
	ASSERT_EQ(m.cols(), kSimilaritySamples);
	const HermiteTrajectory &curve = codebook_->trajectory(4);
	for (int i = 0; i < kSimilaritySamples; ++i)
		EXPECT_LT((m.col(i) - curve(0.6 + 0.05 * i)).cwiseAbs().maxCoeff(), 1e-9) << i;
	// Frame 5 is half-way: the middle sample.
	EXPECT_LT((s.params.row(5).transpose() - m.col(2)).cwiseAbs().maxCoeff(), 1e-12);
	// An unobserved phone takes its stand-in's mean.
	EXPECT_EQ(mean->mean(Zh), mean->mean(Sh));
}

TEST_F(SynthesiserTest, FallsBackForAPhoneTheCodebookLacks)
{
	Result<Synthesiser> syn = Synthesiser::create(*codebook_);
	ASSERT_TRUE(syn.ok());
	// zh has never been seen: sh stands in for it; ch too.
	Result<Synthesis> s = syn->synthesise(test::labels("sil zh aa ch iy sil"));
	ASSERT_TRUE(s.ok()) << s.error().message();
	EXPECT_EQ(s->phones[1].target.phone, Zh);
	EXPECT_EQ(s->phones[1].source, Sh);
	EXPECT_EQ(s->phones[3].source, Sh);
	for (uint32_t u = s->phones[1].firstUnit;
	     u < s->phones[1].firstUnit + s->phones[1].unitCount; ++u)
		EXPECT_EQ(codebook_->segments()[static_cast<size_t>(s->units[u].segment)].phone,
		          Sh);
	EXPECT_TRUE(s->params.allFinite());
}

TEST_F(SynthesiserTest, FrameCountPadsWithTheLastPhoneOrCuts)
{
	SynthesisOptions o;
	o.smoothingHz = 0;
	Result<Synthesiser> syn = Synthesiser::create(*codebook_, o);
	ASSERT_TRUE(syn.ok());
	const std::vector<Label> l = test::labels("sil m aa sil", 0.2); // 20 frames
	Synthesis s;
	ASSERT_TRUE(syn->synthesise(l, s, 25).ok());
	ASSERT_EQ(s.frames(), 25u);
	for (Eigen::Index f = 20; f < 25; ++f)
		EXPECT_EQ(s.params.row(f), s.params.row(20));
	ASSERT_TRUE(syn->synthesise(l, s, 12).ok());
	EXPECT_EQ(s.frames(), 12u);
	EXPECT_FALSE(syn->synthesise(l, s, -1).ok());
}

TEST_F(SynthesiserTest, RefusesBadInputWithClearErrors)
{
	Result<Synthesiser> syn = Synthesiser::create(*codebook_);
	ASSERT_TRUE(syn.ok());
	Result<Synthesis> s = syn->synthesise(std::vector<Label>{});
	ASSERT_FALSE(s.ok());
	EXPECT_NE(s.error().message().find("no phones"), std::string::npos);
	s = syn->synthesise(std::vector<Label>{ { 0, 2000000, "sil" }, { 2000000, 4000000, "q" } });
	ASSERT_FALSE(s.ok());
	EXPECT_NE(s.error().message().find("'q'"), std::string::npos) << s.error().message();

	SynthesisOptions o;
	o.units = 0;
	EXPECT_FALSE(Synthesiser::create(*codebook_, o).ok());
	o = {};
	o.context = -1;
	EXPECT_FALSE(Synthesiser::create(*codebook_, o).ok());
	o = {};
	o.smoothingHz = std::nan("");
	EXPECT_FALSE(Synthesiser::create(*codebook_, o).ok());
	for (int k : { 0, 17 }) {
		o = {};
		o.samplesPerFrame = k;
		EXPECT_FALSE(Synthesiser::create(*codebook_, o).ok()) << k;
	}
	for (double w : { 0.0, -1.0, std::nan("") }) {
		o = {};
		o.closureWeight = w;
		EXPECT_FALSE(Synthesiser::create(*codebook_, o).ok()) << w;
	}
	Codebook empty;
	Result<Synthesiser> none = Synthesiser::create(empty);
	ASSERT_FALSE(none.ok());
	EXPECT_EQ(none.error().code(), ErrorCode::InvalidArgument);
	EXPECT_FALSE(PhoneMeanBaseline::create(empty).ok());
	EXPECT_FALSE(SingleUnitBaseline::create(empty).ok());
}

TEST_F(SynthesiserTest, DoesNotAllocatePerFrame)
{
	Result<Synthesiser> syn = Synthesiser::create(*codebook_);
	ASSERT_TRUE(syn.ok());
	// The same phones, short and four times as long.
	const std::vector<Label> shortOne = test::labels(kSentence, 0.08);
	const std::vector<Label> longOne = test::labels(kSentence, 0.32);
	Synthesis out;
	ASSERT_TRUE(syn->synthesise(longOne, out).ok()); // warm up
	auto count = [&](const std::vector<Label> &l) {
		const long before = gNews.load();
		EXPECT_TRUE(syn->synthesise(l, out).ok());
		return gNews.load() - before;
	};
	const long a = count(shortOne);
	const long b = count(longOne);
	EXPECT_EQ(a, b);
	EXPECT_LE(b, 3); // the per-utterance phone list, nothing per phone or frame
}

TEST_F(SynthesiserTest, RendersLandmarksImagesAndFramesWithTheModel)
{
	const FaceModel &model = test::syntheticModel();
	Result<SynthesisedFace> r = SynthesisedFace::create(model, *codebook_);
	ASSERT_TRUE(r.ok()) << r.error().message();
	Result<Synthesiser> syn = Synthesiser::create(*codebook_);
	ASSERT_TRUE(syn.ok());
	Result<Synthesis> s = syn->synthesise(test::labels("sil m aa sil"));
	ASSERT_TRUE(s.ok());

	const size_t f = 7;
	FaceEncoding e;
	e.pose = codebook_->meanPose();
	e.bs = s->params.row(f).head(s->shapeParams).transpose();
	e.ba = s->params.row(f).tail(s->appearanceParams).transpose();
	ShapeVector got;
	r->landmarks(*s, f, got);
	EXPECT_LT((got - model.landmarks(e)).cwiseAbs().maxCoeff(), 1e-9);
	LandmarkTable table = r->landmarks(*s);
	ASSERT_EQ(table.rows(), s->frames());
	EXPECT_EQ(table.numPoints, model.shape().numPoints());
	EXPECT_EQ(table.row(f)[3], got[3]);

	cv::Mat normalised, expected;
	std::vector<float> scratch;
	r->shapeNormalisedImage(*s, f, normalised);
	model.shapeNormalisedImage(e.ba, expected, scratch);
	ASSERT_EQ(normalised.size(), model.warp().size());
	EXPECT_EQ(cv::norm(normalised, expected, cv::NORM_INF), 0.0);

	const cv::Mat background(test::kImageSize, test::kImageSize, CV_8UC3,
	                         cv::Scalar(0, 255, 0));
	cv::Mat frame;
	r->frame(*s, f, background, frame);
	ASSERT_EQ(frame.size(), background.size());
	// The face covers the landmarks' centroid, and the corners stay background.
	const Eigen::Vector2d c = shapeCentroid(got);
	const cv::Vec3b centre =
	        frame.at<cv::Vec3b>(static_cast<int>(c.y()), static_cast<int>(c.x()));
	EXPECT_NE(centre, cv::Vec3b(0, 255, 0));
	EXPECT_EQ(frame.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 255, 0));
}

TEST_F(SynthesiserTest, RefusesAModelTheCodebookWasNotMadeWith)
{
	// Another model: two shape modes instead of three, so another face space.
	const test::FaceSet set = test::trainingFaces(8);
	FaceModelOptions options = test::syntheticModelOptions();
	options.shape.maxComponents = 2;
	Result<FaceModel> other = FaceModel::train(set.images, set.shapes, options);
	ASSERT_TRUE(other.ok());
	Result<SynthesisedFace> r = SynthesisedFace::create(*other, *codebook_);
	ASSERT_FALSE(r.ok());
	EXPECT_EQ(r.error().code(), ErrorCode::InvalidArgument);
	// Told apart by the fingerprint where the models' fingerprints differ, else by
	// the face space's size.
	const std::string expected = other->fingerprint() != codebook_->modelFingerprint()
	                                     ? "another face model"
	                                     : "is not the model's";
	EXPECT_NE(r.error().message().find(expected), std::string::npos) << r.error().message();
}

} // namespace
} // namespace th
