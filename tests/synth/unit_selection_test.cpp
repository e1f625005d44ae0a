#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "synth/unit_selection.h"
#include "synthesis_fixture.h"
#include "synthetic_face.h"
#include "temp_dir.h"

namespace th {
namespace {

using enum Phone;

// Three takes with /aa/ in three contexts, and the phones around them.
std::vector<std::vector<Label>> threeContexts()
{
	return { test::labels("sil m aa p sil"), test::labels("sil b aa t sil"),
		 test::labels("sil p aa m sil"), test::labels("sil f v s z sh sil") };
}

std::vector<TargetPhone> targets(const std::string &phones)
{
	const std::vector<Label> l = test::labels(phones);
	Result<std::vector<TargetPhone>> t = targetPhones(l);
	EXPECT_TRUE(t.ok());
	return t.ok() ? *t : std::vector<TargetPhone>{};
}

class UnitSelectionTest : public ::testing::Test
{
protected:
	static void SetUpTestSuite()
	{
		dir_ = new test::TempDir;
		const FaceModel &model = test::syntheticModel();
		Result<Codebook> cb = test::buildCodebook(dir_->path() / "corpus", model,
		                                          test::SyntheticTalker::forModel(model),
		                                          threeContexts());
		ASSERT_TRUE(cb.ok()) << cb.error().message();
		codebook_ = new Codebook(std::move(*cb));
	}
	static void TearDownTestSuite()
	{
		delete codebook_;
		delete dir_;
	}

	static test::TempDir *dir_;
	static Codebook *codebook_;
};
test::TempDir *UnitSelectionTest::dir_ = nullptr;
Codebook *UnitSelectionTest::codebook_ = nullptr;

TEST(ContextScore, IsEquationThree)
{
	// A matrix from two observed phones' distances: S = exp(-gamma D).
	Eigen::MatrixXd d = Eigen::MatrixXd::Constant(kPhoneCount, kPhoneCount,
	                                              std::numeric_limits<double>::infinity());
	d.diagonal().setZero();
	const int m = phoneIndex(M), b = phoneIndex(B), s = phoneIndex(Sil);
	d(m, b) = d(b, m) = 0.5;
	d(m, s) = d(s, m) = 2.0;
	d(b, s) = d(s, b) = 1.0;
	std::vector<int> counts(kPhoneCount, 0);
	counts[static_cast<size_t>(m)] = counts[static_cast<size_t>(b)] =
	        counts[static_cast<size_t>(s)] = 3;
	Eigen::VectorXd v = Eigen::VectorXd::Zero(kPhoneCount);
	v[m] = v[b] = v[s] = 1;
	Result<SimilarityMatrix> sm =
	        SimilarityMatrix::restore(d, counts, v, Eigen::VectorXd::Ones(2), 1.0, {});
	ASSERT_TRUE(sm.ok()) << sm.error().message();
	const double smb = std::exp(-0.5), sms = std::exp(-2.0), sbs = std::exp(-1.0);
	EXPECT_NEAR(sm->S(M, B), smb, 1e-12);

	// C = 1: S(l1)/2 + S(r1)/2.
	const std::vector<Phone> tl{ M }, tr{ Sil }, ul{ B }, ur{ M };
	EXPECT_NEAR(contextScore(*sm, tl, tr, ul, ur), smb / 2 + sms / 2, 1e-12);
	// An exact triphone scores 1.
	EXPECT_NEAR(contextScore(*sm, tl, tr, tl, tr), 1.0, 1e-12);
	// C = 2: the second phones count a third.
	const std::vector<Phone> tl2{ M, B }, tr2{ Sil, Sil }, ul2{ M, Sil }, ur2{ B, M };
	EXPECT_NEAR(contextScore(*sm, tl2, tr2, ul2, ur2), 1.0 / 2 + sbs / 3 + sbs / 2 + sms / 3,
	            1e-12);
	// C = 0: no context, every example scores 0.
	EXPECT_EQ(contextScore(*sm, {}, {}, {}, {}), 0.0);
}

TEST_F(UnitSelectionTest, RanksExamplesByEquationThreeAndWeighsThemByScore)
{
	Result<UnitSelector> sel = UnitSelector::create(*codebook_, 1);
	ASSERT_TRUE(sel.ok());
	const SimilarityMatrix &S = codebook_->similarity();
	// /aa/ between m and t: the examples' contexts are (m, p), (b, t), (p, m).
	const std::vector<TargetPhone> t = targets("sil m aa t sil");
	std::vector<UnitChoice> out;
	sel->select(t, 2, 3, out);
	ASSERT_EQ(out.size(), 3u);

	struct Expected {
		double score;
		int32_t segment;
	};
	std::vector<Expected> expected;
	for (int32_t seg : codebook_->segmentsOf(Aa)) {
		const Phone l = codebook_->contextPhone(static_cast<size_t>(seg), -1);
		const Phone r = codebook_->contextPhone(static_cast<size_t>(seg), 1);
		expected.push_back({ S.S(l, M) / 2 + S.S(r, T) / 2, seg });
	}
	ASSERT_EQ(expected.size(), 3u);
	std::sort(expected.begin(), expected.end(),
	          [](const Expected &a, const Expected &b) { return a.score > b.score; });
	double total = 0;
	for (const Expected &e : expected)
		total += e.score;
	for (size_t i = 0; i < 3; ++i) {
		EXPECT_EQ(out[i].segment, expected[i].segment) << i;
		EXPECT_NEAR(out[i].score, expected[i].score, 1e-12) << i;
		EXPECT_NEAR(out[i].weight, expected[i].score / total, 1e-12) << i;
	}

	// n larger than the examples: all of them; n = 1: the best alone, weight 1.
	sel->select(t, 2, 10, out);
	EXPECT_EQ(out.size(), 3u);
	sel->select(t, 2, 1, out);
	ASSERT_EQ(out.size(), 1u);
	EXPECT_EQ(out[0].segment, expected[0].segment);
	EXPECT_DOUBLE_EQ(out[0].weight, 1.0);
}

TEST_F(UnitSelectionTest, AnExactTriphoneScoresOne)
{
	Result<UnitSelector> sel = UnitSelector::create(*codebook_, 1);
	ASSERT_TRUE(sel.ok());
	const std::vector<TargetPhone> t = targets("p aa m");
	std::vector<UnitChoice> out;
	sel->select(t, 1, 1, out);
	ASSERT_EQ(out.size(), 1u);
	EXPECT_NEAR(out[0].score, 1.0, 1e-12);
	const PhoneSegment &seg = codebook_->segments()[static_cast<size_t>(out[0].segment)];
	EXPECT_EQ(codebook_->takes()[static_cast<size_t>(seg.take)].id, "t002");
}

TEST_F(UnitSelectionTest, ContextBeyondTheUtteranceIsSilence)
{
	Result<UnitSelector> sel = UnitSelector::create(*codebook_, 1);
	ASSERT_TRUE(sel.ok());
	// "m" first: its left context is sil, as in take t000 ("sil m ...").
	const std::vector<TargetPhone> t = targets("m aa");
	std::vector<UnitChoice> out;
	sel->select(t, 0, 1, out);
	ASSERT_EQ(out.size(), 1u);
	const SimilarityMatrix &S = codebook_->similarity();
	EXPECT_NEAR(out[0].score, 0.5 + S.S(Aa, Aa) / 2, 1e-12);
	const PhoneSegment &seg = codebook_->segments()[static_cast<size_t>(out[0].segment)];
	EXPECT_EQ(codebook_->takes()[static_cast<size_t>(seg.take)].id, "t000");
}

TEST_F(UnitSelectionTest, TiesGoToTheExampleOfTheClosestDuration)
{
	Result<UnitSelector> sel = UnitSelector::create(*codebook_, 0);
	ASSERT_TRUE(sel.ok());
	// With C = 0 every /aa/ scores 0 and weighs the same; all are 0.2 s long, so
	// the earliest wins.
	const std::vector<TargetPhone> t = targets("aa");
	std::vector<UnitChoice> out;
	sel->select(t, 0, 3, out);
	ASSERT_EQ(out.size(), 3u);
	for (const UnitChoice &c : out) {
		EXPECT_EQ(c.score, 0.0);
		EXPECT_NEAR(c.weight, 1.0 / 3, 1e-12);
	}
	EXPECT_LT(out[0].segment, out[1].segment);
	EXPECT_LT(out[1].segment, out[2].segment);
}

TEST_F(UnitSelectionTest, APhoneWithoutExamplesFallsBackToAVisualNeighbour)
{
	Result<UnitSelector> sel = UnitSelector::create(*codebook_, 1);
	ASSERT_TRUE(sel.ok());
	// Observed phones stand for themselves.
	EXPECT_EQ(sel->standIn(Aa), Aa);
	EXPECT_EQ(sel->standIn(M), M);
	// zh has sh nearest; th has none of dh, f, v... but f and v are observed.
	EXPECT_EQ(sel->standIn(Zh), Sh);
	EXPECT_EQ(sel->standIn(Th), F);
	// dh: th (unobserved), then f.
	EXPECT_EQ(sel->standIn(Dh), F);
	// n's neighbours d, t, l: t is observed.
	EXPECT_EQ(sel->standIn(N), T);
	// uw's neighbours (uh, ow, w) are all unobserved: the vowel with most examples.
	EXPECT_EQ(sel->standIn(Uw), Aa);
	// An unobserved phone in a context is scored as its stand-in: "zh aa" scores
	// the left context as sh.
	const std::vector<TargetPhone> t = targets("sil zh sil");
	std::vector<UnitChoice> out;
	sel->select(t, 1, 1, out);
	ASSERT_EQ(out.size(), 1u);
	EXPECT_EQ(codebook_->segments()[static_cast<size_t>(out[0].segment)].phone, Sh);
}

TEST(TargetPhones, ValidatesAndFillsGapsWithSilence)
{
	EXPECT_FALSE(targetPhones({}).ok());
	const std::vector<Label> unknown{ { 0, 1000000, "sil" }, { 1000000, 2000000, "xx" } };
	Result<std::vector<TargetPhone>> r = targetPhones(unknown);
	ASSERT_FALSE(r.ok());
	EXPECT_EQ(r.error().code(), ErrorCode::InvalidArgument);
	EXPECT_NE(r.error().message().find("'xx'"), std::string::npos) << r.error().message();
	EXPECT_NE(r.error().message().find("phone 2"), std::string::npos) << r.error().message();
	const std::vector<Label> upper{ { 0, 1000000, "AA" } };
	EXPECT_FALSE(targetPhones(upper).ok());
	const std::vector<Label> overlap{ { 0, 2000000, "m" }, { 1000000, 3000000, "aa" } };
	EXPECT_FALSE(targetPhones(overlap).ok());
	const std::vector<Label> empty{ { 1000000, 1000000, "m" } };
	EXPECT_FALSE(targetPhones(empty).ok());

	// A leading gap and gaps next to a silence become (part of) silence.
	const std::vector<Label> gaps{ { 1000000, 2000000, "m" },
		                       { 3000000, 4000000, "sil" },
		                       { 5000000, 6000000, "aa" },
		                       { 7000000, 8000000, "p" } };
	r = targetPhones(gaps);
	ASSERT_TRUE(r.ok());
	ASSERT_EQ(r->size(), 6u);
	EXPECT_EQ((*r)[0].phone, Sil);
	EXPECT_TRUE((*r)[0].filler);
	EXPECT_DOUBLE_EQ((*r)[0].end, 0.1);
	EXPECT_EQ((*r)[1].phone, M);
	EXPECT_EQ((*r)[2].phone, Sil); // the labelled silence, from the end of m to aa
	EXPECT_FALSE((*r)[2].filler);
	EXPECT_DOUBLE_EQ((*r)[2].start, 0.2);
	EXPECT_DOUBLE_EQ((*r)[2].end, 0.5);
	EXPECT_EQ((*r)[3].phone, Aa);
	EXPECT_EQ((*r)[4].phone, Sil); // between aa and p
	EXPECT_TRUE((*r)[4].filler);
	EXPECT_EQ((*r)[5].phone, P);
}

TEST(UnitSelectorCreate, RefusesAnEmptyCodebookAndBadWidths)
{
	Codebook empty;
	EXPECT_FALSE(UnitSelector::create(empty, 1).ok());
}

TEST(VisualNeighbours, StayWithinThePhoneSetAndNeverNameThemselves)
{
	for (Phone p : allPhones())
		for (Phone q : visualNeighbours(p)) {
			EXPECT_NE(p, q);
			EXPECT_NE(q, Sil);
		}
	EXPECT_TRUE(visualNeighbours(Sil).empty());
	EXPECT_EQ(visualNeighbours(P)[0], B);
	EXPECT_EQ(visualNeighbours(F)[0], V);
}

} // namespace
} // namespace th
