#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "synth/similarity_heat_map.h"
#include "synth/similarity_matrix.h"

namespace th {
namespace {

constexpr int L = kSimilaritySamples;

// A face space of two shape and two appearance parameters whose appearance
// parameters are on a scale a thousand times larger, as in a real model.
ParameterSpace space(double appearanceScale = 1000)
{
	ParameterSpace s;
	s.shapeParams = 2;
	s.appearanceParams = 2;
	s.modelVariances.resize(4);
	s.modelVariances << 4, 1, 9 * appearanceScale * appearanceScale,
	        1 * appearanceScale * appearanceScale;
	s.corpusStdDev = s.modelVariances.cwiseSqrt();
	return s;
}

// Observations: each phone has a pattern (dims x 5, in standard deviations);
// every observation is the pattern plus noise of `spread`, converted to raw units.
struct Observations {
	std::vector<Phone> phones;
	Eigen::MatrixXd samples;

	void add(Phone p, const Eigen::MatrixXd &pattern, double spread, int count,
	         std::mt19937 &rng, const ParameterSpace &s)
	{
		std::normal_distribution<double> noise(0, 1);
		for (int n = 0; n < count; ++n) {
			Eigen::RowVectorXd row(4 * L);
			for (int k = 0; k < 4; ++k)
				for (int l = 0; l < L; ++l)
					row[k * L + l] = (pattern(k, l) + spread * noise(rng)) *
					                 std::sqrt(s.modelVariances[k]);
			samples.conservativeResize(samples.rows() + 1, 4 * L);
			samples.row(samples.rows() - 1) = row;
			phones.push_back(p);
		}
	}
};

Eigen::MatrixXd pattern(double a, double b, double c, double d)
{
	Eigen::MatrixXd p(4, L);
	const Eigen::RowVectorXd ramp = Eigen::RowVectorXd::LinSpaced(L, -1, 1);
	p.row(0) = a * ramp;
	p.row(1) = Eigen::RowVectorXd::Constant(L, b);
	p.row(2) = c * ramp.cwiseAbs2();
	p.row(3) = Eigen::RowVectorXd::Constant(L, d);
	return p;
}

// Bilabials alike, labiodentals alike, an open vowel far from both.
Observations classes(const ParameterSpace &s, double spread = 0.05)
{
	std::mt19937 rng(42);
	Observations o;
	o.add(Phone::P, pattern(1, -2, 0.5, 1), spread, 20, rng, s);
	o.add(Phone::B, pattern(1, -2, 0.5, 1.05), spread, 20, rng, s);
	o.add(Phone::M, pattern(1.1, -1.9, 0.5, 1), spread, 20, rng, s);
	o.add(Phone::F, pattern(-1, 0, 1, -1), spread, 20, rng, s);
	o.add(Phone::V, pattern(-1, 0.05, 1, -1), spread, 20, rng, s);
	o.add(Phone::Aa, pattern(0, 2, -1, 2), spread, 20, rng, s);
	return o;
}

SimilarityMatrix computeOrDie(const Observations &o, const ParameterSpace &s,
                              const SimilarityOptions &opt = {})
{
	Result<SimilarityMatrix> m = SimilarityMatrix::compute(o.phones, o.samples, s, opt);
	EXPECT_TRUE(m) << (m ? "" : m.error().message());
	return m ? std::move(*m) : SimilarityMatrix{};
}

TEST(SimilarityMatrix, AlikePhonesAreMostSimilar)
{
	const ParameterSpace s = space();
	const SimilarityMatrix m = computeOrDie(classes(s), s);
	for (Phone p : { Phone::P, Phone::B, Phone::M }) {
		const std::vector<RankedPhone> top = m.mostSimilar(p, 2);
		ASSERT_EQ(top.size(), 2u);
		for (const RankedPhone &r : top)
			EXPECT_TRUE(r.phone == Phone::P || r.phone == Phone::B ||
			            r.phone == Phone::M)
			        << phoneName(p) << ": " << phoneName(r.phone);
		EXPECT_GT(top[0].similarity, top[1].similarity - 1e-15);
	}
	EXPECT_EQ(m.mostSimilar(Phone::F, 1)[0].phone, Phone::V);
	EXPECT_EQ(m.mostSimilar(Phone::V, 1)[0].phone, Phone::F);
	// The scale of Eq. (2): 1 on the diagonal, symmetric, in (0, 1) elsewhere.
	EXPECT_EQ(m.S(Phone::P, Phone::P), 1.0);
	EXPECT_EQ(m.S(Phone::P, Phone::Aa), m.S(Phone::Aa, Phone::P));
	EXPECT_GT(m.S(Phone::P, Phone::B), m.S(Phone::P, Phone::Aa));
	EXPECT_GT(m.S(Phone::P, Phone::Aa), 0.0);
	EXPECT_EQ(m.observations(Phone::P), 20);
	// mostSimilar(k) is capped by the number of other observed phones.
	EXPECT_EQ(m.mostSimilar(Phone::P, 100).size(), 5u);
}

TEST(SimilarityMatrix, EquationOneByHand)
{
	// Two phones, one observation each besides a second one for variability; the
	// terms of Eq. (1) computed here independently of the implementation.
	const ParameterSpace s = space(1); // all parameters on one scale
	Observations o;
	std::mt19937 rng(1);
	o.add(Phone::Aa, pattern(1, 0, 0, 0), 0.3, 3, rng, s);
	o.add(Phone::Iy, pattern(0, 1, 0, 0.5), 0.6, 4, rng, s);
	for (VariabilityWeight vw : { VariabilityWeight::None, VariabilityWeight::TotalArea,
	                              VariabilityWeight::MeanArea }) {
		SimilarityOptions opt;
		opt.variability = vw;
		opt.gamma = 0.7;
		const SimilarityMatrix m = computeOrDie(o, s, opt);

		// Units: standard deviations; w_k: share of the own model's variance.
		const Eigen::Vector4d unit = s.modelVariances.cwiseSqrt().cwiseInverse();
		Eigen::Vector4d w;
		w << 4.0 / 5, 1.0 / 5, 9.0 / 10, 1.0 / 10;
		Eigen::MatrixXd mean[2] = { Eigen::MatrixXd::Zero(4, L),
			                    Eigen::MatrixXd::Zero(4, L) };
		const int count[2] = { 3, 4 };
		auto at = [&](Eigen::Index r, int k, int l) {
			return o.samples(r, k * L + l) * unit[k];
		};
		for (Eigen::Index r = 0; r < o.samples.rows(); ++r)
			for (int k = 0; k < 4; ++k)
				for (int l = 0; l < L; ++l)
					mean[r < 3 ? 0 : 1](k, l) +=
					        at(r, k, l) / count[r < 3 ? 0 : 1];
		// Area between each observation and the mean: trapezoids over [0, 1].
		double area[2] = { 0, 0 };
		for (Eigen::Index r = 0; r < o.samples.rows(); ++r) {
			const int p = r < 3 ? 0 : 1;
			for (int k = 0; k < 4; ++k)
				for (int l = 0; l + 1 < L; ++l)
					area[p] += w[k] * 0.25 * 0.5 *
					           (std::abs(at(r, k, l) - mean[p](k, l)) +
					            std::abs(at(r, k, l + 1) - mean[p](k, l + 1)));
		}
		double v[2] = { 1, 1 };
		if (vw == VariabilityWeight::TotalArea) {
			v[0] = area[0];
			v[1] = area[1];
		} else if (vw == VariabilityWeight::MeanArea) {
			v[0] = area[0] / 3;
			v[1] = area[1] / 4;
		}
		const double norm = (v[0] + v[1]) / 2; // proportional: mean v of 1
		v[0] /= norm;
		v[1] /= norm;
		double d = 0;
		for (int k = 0; k < 4; ++k)
			for (int l = 0; l < L; ++l)
				d += std::pow((v[0] * mean[0](k, l) - v[1] * mean[1](k, l)) * w[k],
				              2);
		EXPECT_NEAR(m.D(Phone::Aa, Phone::Iy), d, 1e-12 * d) << variabilityWeightName(vw);
		EXPECT_NEAR(m.S(Phone::Aa, Phone::Iy), std::exp(-0.7 * d), 1e-12);
		EXPECT_NEAR(m.variability()[phoneIndex(Phone::Aa)], v[0], 1e-12);
		EXPECT_NEAR(m.variability()[phoneIndex(Phone::Iy)], v[1], 1e-12);
		EXPECT_EQ(m.gamma(), 0.7);
	}
}

TEST(SimilarityMatrix, TotalAreaGrowsWithVariabilityAndCount)
{
	const ParameterSpace s = space();
	std::mt19937 rng(3);
	Observations o;
	o.add(Phone::Aa, pattern(1, 0, 0, 0), 0.1, 10, rng, s);
	o.add(Phone::Iy, pattern(0, 1, 0, 0), 0.4, 10, rng, s);
	o.add(Phone::Uw, pattern(0, 0, 1, 0), 0.1, 40, rng, s);
	SimilarityOptions literal;
	literal.variability = VariabilityWeight::TotalArea;
	const SimilarityMatrix total = computeOrDie(o, s, literal);
	const Eigen::VectorXd &v = total.variability();
	// Four times the spread: about four times the area; four times the observations:
	// about four times the total area (the literal reading of Section 4.2).
	EXPECT_NEAR(v[phoneIndex(Phone::Iy)] / v[phoneIndex(Phone::Aa)], 4, 0.8);
	EXPECT_NEAR(v[phoneIndex(Phone::Uw)] / v[phoneIndex(Phone::Aa)], 4, 0.8);
	EXPECT_NEAR(
	        (v[phoneIndex(Phone::Aa)] + v[phoneIndex(Phone::Iy)] + v[phoneIndex(Phone::Uw)]) /
	                3,
	        1, 1e-12);
	EXPECT_EQ(v[phoneIndex(Phone::P)], 0); // unobserved

	const SimilarityMatrix mean = computeOrDie(o, s); // the default: MeanArea
	EXPECT_NEAR(mean.variability()[phoneIndex(Phone::Uw)] /
	                    mean.variability()[phoneIndex(Phone::Aa)],
	            1, 0.25);
}

TEST(SimilarityMatrix, HowOftenAPhoneIsSeenDoesNotMakeItDifferent)
{
	// Why MeanArea is the default: two phones that look the same and vary alike,
	// one seen four times as often. Per observation they are alike; the literal
	// total area scales one mean by four and calls them far apart.
	const ParameterSpace s = space();
	std::mt19937 rng(5);
	Observations o;
	o.add(Phone::F, pattern(-1, 0, 1, -1), 0.1, 10, rng, s);
	o.add(Phone::V, pattern(-1, 0, 1, -1), 0.1, 40, rng, s);
	o.add(Phone::Aa, pattern(0, 2, -1, 2), 0.1, 20, rng, s);
	o.add(Phone::Iy, pattern(1, 1, 0, -2), 0.1, 20, rng, s);
	const SimilarityMatrix mean = computeOrDie(o, s);
	EXPECT_EQ(mean.mostSimilar(Phone::F, 1).at(0).phone, Phone::V);
	EXPECT_GT(mean.S(Phone::F, Phone::V), 0.9);
	SimilarityOptions literal;
	literal.variability = VariabilityWeight::TotalArea;
	const SimilarityMatrix total = computeOrDie(o, s, literal);
	EXPECT_GT(total.D(Phone::F, Phone::V), 20 * mean.D(Phone::F, Phone::V));
}

TEST(SimilarityMatrix, APhoneSeenOnceGetsANeutralVariability)
{
	// One observation is its own mean (area 0): v = 0 would shrink it to the
	// origin. It gets the mean v of the measured phones instead, 1 after scaling.
	const ParameterSpace s = space();
	std::mt19937 rng(6);
	Observations o;
	o.add(Phone::F, pattern(-1, 0, 1, -1), 0.1, 1, rng, s);
	o.add(Phone::V, pattern(-1, 0, 1, -1), 0.1, 10, rng, s);
	o.add(Phone::Aa, pattern(0, 2, -1, 2), 0.3, 10, rng, s);
	for (VariabilityWeight vw : { VariabilityWeight::TotalArea, VariabilityWeight::MeanArea,
	                              VariabilityWeight::InverseMeanArea }) {
		SimilarityOptions opt;
		opt.variability = vw;
		const SimilarityMatrix m = computeOrDie(o, s, opt);
		EXPECT_NEAR(m.variability()[phoneIndex(Phone::F)], 1, 1e-12)
		        << variabilityWeightName(vw);
		EXPECT_GT(m.variability()[phoneIndex(Phone::Aa)], 0);
		EXPECT_NE(m.variability()[phoneIndex(Phone::Aa)],
		          m.variability()[phoneIndex(Phone::V)]);
	}
	EXPECT_EQ(computeOrDie(o, s).mostSimilar(Phone::F, 1).at(0).phone, Phone::V);
}

TEST(SimilarityMatrix, StandardDeviationUnitsMakeTheScaleIrrelevant)
{
	// The same faces with appearance measured on another scale: in units of each
	// parameter's standard deviation nothing changes; in raw units everything does.
	const ParameterSpace a = space(1000), b = space(1);
	const SimilarityMatrix ma = computeOrDie(classes(a), a);
	const SimilarityMatrix mb = computeOrDie(classes(b), b);
	EXPECT_NEAR((ma.similarities() - mb.similarities()).cwiseAbs().maxCoeff(), 0, 1e-9);
	SimilarityOptions raw;
	raw.units = ParameterUnits::Raw;
	raw.weight = ParameterWeight::None;
	const SimilarityMatrix ra = computeOrDie(classes(a), a, raw);
	const SimilarityMatrix rb = computeOrDie(classes(b), b, raw);
	EXPECT_GT((ra.similarities() - rb.similarities()).cwiseAbs().maxCoeff(), 0.01);

	// Corpus standard deviations equal to the model's give the same matrix.
	SimilarityOptions corpus;
	corpus.units = ParameterUnits::CorpusStdDev;
	const SimilarityMatrix ca = computeOrDie(classes(a), a, corpus);
	EXPECT_NEAR((ca.similarities() - ma.similarities()).cwiseAbs().maxCoeff(), 0, 1e-9);
}

TEST(SimilarityMatrix, ParameterWeightsAreVarianceShares)
{
	const ParameterSpace s = space();
	const Observations o = classes(s);
	SimilarityOptions opt;
	for (ParameterWeight w : { ParameterWeight::ModelShare, ParameterWeight::JointShare,
	                           ParameterWeight::SqrtModelShare, ParameterWeight::None }) {
		opt.weight = w;
		const SimilarityMatrix m = computeOrDie(o, s, opt);
		ASSERT_EQ(m.weights().size(), 4);
		Eigen::Vector4d expect = Eigen::Vector4d::Ones();
		switch (w) {
		case ParameterWeight::ModelShare:
			expect << 0.8, 0.2, 0.9, 0.1;
			break;
		case ParameterWeight::JointShare:
			expect = s.modelVariances / s.modelVariances.sum();
			break;
		case ParameterWeight::SqrtModelShare:
			expect << std::sqrt(0.8), std::sqrt(0.2), std::sqrt(0.9), std::sqrt(0.1);
			break;
		case ParameterWeight::None:
			break;
		}
		EXPECT_NEAR((m.weights() - expect).cwiseAbs().maxCoeff(), 0, 1e-15)
		        << parameterWeightName(w);
	}
}

TEST(SimilarityMatrix, UnobservedPhones)
{
	const ParameterSpace s = space();
	const SimilarityMatrix m = computeOrDie(classes(s), s);
	EXPECT_FALSE(m.observed(Phone::Zh));
	EXPECT_EQ(m.observations(Phone::Zh), 0);
	EXPECT_TRUE(m.mostSimilar(Phone::Zh, 3).empty());
	for (Phone p : allPhones()) {
		EXPECT_EQ(m.S(Phone::Zh, p), p == Phone::Zh ? 1.0 : 0.0);
		EXPECT_EQ(m.S(p, Phone::Zh), p == Phone::Zh ? 1.0 : 0.0);
		if (p != Phone::Zh) {
			EXPECT_TRUE(std::isinf(m.D(Phone::Zh, p)));
		}
	}
	// Unobserved phones never appear among an observed phone's neighbours.
	for (const RankedPhone &r : m.mostSimilar(Phone::P, 40))
		EXPECT_TRUE(m.observed(r.phone));

	// Nothing observed at all: the identity.
	const SimilarityMatrix none =
	        computeOrDie(Observations{ {}, Eigen::MatrixXd(0, 4 * L) }, s);
	EXPECT_EQ(none.similarities(), Eigen::MatrixXd::Identity(kPhoneCount, kPhoneCount));
	EXPECT_EQ(SimilarityMatrix().similarities(), none.similarities());
}

TEST(SimilarityMatrix, AutomaticGammaSpreadsTheScores)
{
	const ParameterSpace s = space();
	const SimilarityMatrix m = computeOrDie(classes(s), s);
	// Six observed phones, fifteen pairs: the median distance maps to 0.5, so
	// seven pairs score above one half, seven below.
	int above = 0, below = 0;
	for (int i = 0; i < kPhoneCount; ++i)
		for (int j = i + 1; j < kPhoneCount; ++j) {
			if (!std::isfinite(m.D(i, j) + 0))
				continue;
			above += m.S(i, j) > 0.5 + 1e-12;
			below += m.S(i, j) < 0.5 - 1e-12;
		}
	EXPECT_EQ(above, 7);
	EXPECT_EQ(below, 7);
	EXPECT_EQ(m.gamma(), m.autoGamma());

	// An explicit gamma is Eq. (2) exactly; setGamma(0) goes back to automatic.
	SimilarityMatrix g = m;
	g.setGamma(2.5);
	EXPECT_EQ(g.gamma(), 2.5);
	EXPECT_NEAR(g.S(Phone::P, Phone::F), std::exp(-2.5 * g.D(Phone::P, Phone::F)), 1e-15);
	g.setGamma(0);
	EXPECT_EQ(g.similarities(), m.similarities());
}

TEST(SimilarityMatrix, RestoreGivesTheSameMatrix)
{
	const ParameterSpace s = space();
	const SimilarityMatrix m = computeOrDie(classes(s), s);
	Result<SimilarityMatrix> r = SimilarityMatrix::restore(
	        m.distances(), m.counts(), m.variability(), m.weights(), m.gamma(), m.options());
	ASSERT_TRUE(r) << r.error().message();
	EXPECT_EQ(r->similarities(), m.similarities());
	EXPECT_EQ(r->distances(), m.distances());
	EXPECT_EQ(r->observations(Phone::P), 20);

	Eigen::MatrixXd asym = m.distances();
	asym(phoneIndex(Phone::P), phoneIndex(Phone::B)) += 1;
	EXPECT_FALSE(SimilarityMatrix::restore(asym, m.counts(), m.variability(), m.weights(),
	                                       m.gamma(), m.options()));
	EXPECT_FALSE(SimilarityMatrix::restore(m.distances(), m.counts(), m.variability(),
	                                       m.weights(), -1, m.options()));
	std::vector<int> counts(m.counts().begin(), m.counts().end());
	counts[phoneIndex(Phone::Zh)] = 3; // observed, but its distances are infinite
	EXPECT_FALSE(SimilarityMatrix::restore(m.distances(), counts, m.variability(), m.weights(),
	                                       m.gamma(), m.options()));
}

TEST(SimilarityMatrix, RefusesBadInput)
{
	const ParameterSpace s = space();
	Observations o = classes(s);
	std::vector<Phone> fewer(o.phones.begin(), o.phones.end() - 1);
	EXPECT_FALSE(SimilarityMatrix::compute(fewer, o.samples, s));
	Eigen::MatrixXd narrow = o.samples.leftCols(4 * L - 1);
	EXPECT_FALSE(SimilarityMatrix::compute(o.phones, narrow, s));
	Eigen::MatrixXd nan = o.samples;
	nan(3, 3) = std::nan("");
	EXPECT_FALSE(SimilarityMatrix::compute(o.phones, nan, s));
	ParameterSpace zero = s;
	zero.modelVariances[2] = 0;
	Result<SimilarityMatrix> r = SimilarityMatrix::compute(o.phones, o.samples, zero);
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("parameter 2"), std::string::npos);
}

TEST(SimilarityMatrix, OptionNames)
{
	for (ParameterUnits u :
	     { ParameterUnits::Raw, ParameterUnits::ModelStdDev, ParameterUnits::CorpusStdDev })
		EXPECT_EQ(*parseParameterUnits(parameterUnitsName(u)), u);
	for (VariabilityWeight v :
	     { VariabilityWeight::None, VariabilityWeight::TotalArea, VariabilityWeight::MeanArea,
	       VariabilityWeight::InverseMeanArea })
		EXPECT_EQ(*parseVariabilityWeight(variabilityWeightName(v)), v);
	EXPECT_EQ(*parseParameterWeight("sqrt-model-share"), ParameterWeight::SqrtModelShare);
	Result<ParameterUnits> bad = parseParameterUnits("pixels");
	ASSERT_FALSE(bad);
	EXPECT_NE(bad.error().message().find("model-stddev"), std::string::npos);
}

TEST(SimilarityHeatMap, GroupsThePhonesByClassAndGreysTheUnobserved)
{
	const std::vector<Phone> order = phonesByClass();
	ASSERT_EQ(order.size(), static_cast<size_t>(kPhoneCount));
	EXPECT_EQ(std::set<Phone>(order.begin(), order.end()).size(), order.size());
	for (size_t k = 1; k < order.size(); ++k)
		EXPECT_LE(static_cast<int>(phoneClass(order[k - 1])),
		          static_cast<int>(phoneClass(order[k])));

	const ParameterSpace s = space();
	const SimilarityMatrix m = computeOrDie(classes(s), s);
	const cv::Mat img = similarityHeatMap(m);
	ASSERT_EQ(img.type(), CV_8UC3);
	EXPECT_EQ(img.size(), cv::Size(906, 842));
	auto cellOf = [&](Phone row, Phone col) {
		const auto at = [&](Phone p) {
			return static_cast<int>(std::find(order.begin(), order.end(), p) -
			                        order.begin());
		};
		// 34 px of names, then 20 px a cell.
		return img.at<cv::Vec3b>(34 + 20 * at(row) + 10, 34 + 20 * at(col) + 10);
	};
	cv::Mat one(1, 1, CV_8UC1, cv::Scalar(255)), top;
	cv::applyColorMap(one, top, cv::COLORMAP_VIRIDIS);
	EXPECT_EQ(cellOf(Phone::P, Phone::P), top.at<cv::Vec3b>(0, 0)); // S = 1
	EXPECT_EQ(cellOf(Phone::Zh, Phone::P), cv::Vec3b(150, 150, 150));
	EXPECT_NE(cellOf(Phone::P, Phone::B), cellOf(Phone::P, Phone::Aa));
}

} // namespace
} // namespace th
