#include "synth/similarity_matrix.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace th {

// The decisions Section 4.2 leaves open, and why the defaults are what they are.
//
// Units. b_s and b_a are in different units (shape: the normalised landmark
// frame; appearance: grey levels over thousands of pixels), so Eq. (1) cannot sum
// raw differences across them. Each parameter is divided by the standard deviation
// its own principal component has in the model (sqrt of the eigenvalue), which
// makes a unit mean "one standard deviation of the training faces" for every
// parameter; the corpus's own standard deviation is an option.
//
// w_k. "Proportional to the variance captured by the corresponding principal
// component": lambda_k over the total variance of k's own model (ModelShare). The
// shape and appearance models are separate PCAs (Section 3), so the share is
// taken within each; the two then weigh equally in total. Eigenvalues of the two
// models are in different units, so a share over both (JointShare) would in
// practice drop one of them; it is there for comparison.
//
// v_i. "Proportional to the total area between the mean trajectory and all
// observed trajectories". For every observation, the area between its five
// samples and the mean's over normalised time [0, 1] (trapezoids between the
// samples), in the same units and weighted by the same w_k as Eq. (1), so v and D
// measure face space alike. The constant of proportionality is free: v is divided
// by its mean over the observed phones, so D stays in the units of the parameters.
//
// The default is that area per observation (MeanArea), not its sum over the
// phone's observations (TotalArea, the text taken literally, kept as an option).
// The sum grows with the number of observations, so the literal v is mostly a
// phone count: on the 200-take fixture corpus v / count varies by +-20% while v
// varies tenfold, and v multiplies P^i in Eq. (1), so rarely seen phones shrink
// towards the origin and become "similar" to each other whatever they look like
// (dh, oy, zh and uh, 15 to 47 observations each, were each other's nearest at
// S ~ 0.97-0.99), and a phone's similarities change when the corpus merely
// contains more of it. Per observation, v measures what the paper says it is for,
// how much context changes the phone, and that corpus gives Table 1's neighbours
// (t: d; ch: jh, sh; m: p, b; f: v).
// gamma. Eq. (2) only says gamma spreads S over (0, 1). By default it is chosen
// from the distances themselves: the median off-diagonal D between observed
// phones maps to S = 0.5, so a phone's nearest neighbours score well above one
// half and unrelated phones well below, as in Table 1, whatever the units.
//
// Unobserved phones. No mean exists: D is +infinity to every other phone and S
// is 0 there and 1 on the diagonal; observations() says which they are.

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename E>
struct NamedValue {
	const char *name;
	E value;
};

constexpr NamedValue<ParameterUnits> kUnits[] = {
	{ "raw", ParameterUnits::Raw },
	{ "model-stddev", ParameterUnits::ModelStdDev },
	{ "corpus-stddev", ParameterUnits::CorpusStdDev },
};
constexpr NamedValue<ParameterWeight> kWeights[] = {
	{ "none", ParameterWeight::None },
	{ "model-share", ParameterWeight::ModelShare },
	{ "joint-share", ParameterWeight::JointShare },
	{ "sqrt-model-share", ParameterWeight::SqrtModelShare },
};
constexpr NamedValue<VariabilityWeight> kVariability[] = {
	{ "none", VariabilityWeight::None },
	{ "total-area", VariabilityWeight::TotalArea },
	{ "mean-area", VariabilityWeight::MeanArea },
	{ "inverse-mean-area", VariabilityWeight::InverseMeanArea },
};

template <typename E, size_t N>
const char *nameOf(const NamedValue<E> (&table)[N], E value)
{
	for (const auto &e : table)
		if (e.value == value)
			return e.name;
	return "?";
}

template <typename E, size_t N>
Result<E> parseName(const NamedValue<E> (&table)[N], std::string_view name, const char *what)
{
	std::string valid;
	for (const auto &e : table) {
		if (name == e.name)
			return e.value;
		valid += valid.empty() ? "" : ", ";
		valid += e.name;
	}
	return Error{ ErrorCode::InvalidArgument, std::string("unknown ") + what + " '" +
		                                          std::string(name) + "' (one of " + valid +
		                                          ")" };
}

} // namespace

const char *parameterUnitsName(ParameterUnits u)
{
	return nameOf(kUnits, u);
}
const char *parameterWeightName(ParameterWeight w)
{
	return nameOf(kWeights, w);
}
const char *variabilityWeightName(VariabilityWeight v)
{
	return nameOf(kVariability, v);
}
Result<ParameterUnits> parseParameterUnits(std::string_view name)
{
	return parseName(kUnits, name, "parameter units");
}
Result<ParameterWeight> parseParameterWeight(std::string_view name)
{
	return parseName(kWeights, name, "parameter weight");
}
Result<VariabilityWeight> parseVariabilityWeight(std::string_view name)
{
	return parseName(kVariability, name, "variability weight");
}

SimilarityMatrix::SimilarityMatrix()
        : d_(Eigen::MatrixXd::Constant(kPhoneCount, kPhoneCount, kInf)),
          s_(Eigen::MatrixXd::Identity(kPhoneCount, kPhoneCount)),
          v_(Eigen::VectorXd::Zero(kPhoneCount))
{
	d_.diagonal().setZero();
}

Result<SimilarityMatrix> SimilarityMatrix::compute(std::span<const Phone> phones,
                                                   const Eigen::Ref<const Eigen::MatrixXd> &samples,
                                                   const ParameterSpace &space,
                                                   const SimilarityOptions &options)
{
	const int dims = space.dims();
	constexpr int L = kSimilaritySamples;
	auto invalid = [](const std::string &what) {
		return Error{ ErrorCode::InvalidArgument, "similarity matrix: " + what };
	};
	if (space.shapeParams < 0 || space.appearanceParams < 0 || dims == 0)
		return invalid("no parameters");
	if (space.modelVariances.size() != dims || space.corpusStdDev.size() != dims)
		return invalid("variances for " + std::to_string(space.modelVariances.size()) +
		               " parameters, " + std::to_string(dims) + " expected");
	if (samples.cols() != static_cast<Eigen::Index>(dims) * L ||
	    static_cast<size_t>(samples.rows()) != phones.size())
		return invalid("samples are " + std::to_string(samples.rows()) + " x " +
		               std::to_string(samples.cols()) + " for " +
		               std::to_string(phones.size()) + " observations of " +
		               std::to_string(dims) + " parameters");
	if (!samples.allFinite())
		return invalid("a sample is not finite");
	for (Eigen::Index k = 0; k < dims; ++k)
		if (!(space.modelVariances[k] > 0) || !std::isfinite(space.modelVariances[k]) ||
		    !(space.corpusStdDev[k] >= 0) || !std::isfinite(space.corpusStdDev[k]))
			return invalid("parameter " + std::to_string(k) +
			               " has a non-positive or non-finite variance");
	if (!(options.autoGammaQuantile > 0 && options.autoGammaQuantile < 1))
		return invalid("the automatic gamma's quantile must be in (0, 1)");
	if (!std::isfinite(options.gamma))
		return invalid("gamma is not finite");

	// Units: raw parameter k is multiplied by unit[k].
	Eigen::VectorXd unit(dims);
	for (Eigen::Index k = 0; k < dims; ++k) {
		switch (options.units) {
		case ParameterUnits::Raw:
			unit[k] = 1;
			break;
		case ParameterUnits::ModelStdDev:
			unit[k] = 1 / std::sqrt(space.modelVariances[k]);
			break;
		case ParameterUnits::CorpusStdDev:
			// A parameter that never varies in the corpus tells phones nothing apart.
			unit[k] = space.corpusStdDev[k] > 0 ? 1 / space.corpusStdDev[k] : 0;
			break;
		}
	}

	// w_k of Eq. (1).
	const auto ts = static_cast<Eigen::Index>(space.shapeParams);
	const double shapeTotal = space.modelVariances.head(ts).sum();
	const double appTotal = space.modelVariances.tail(dims - ts).sum();
	const double jointTotal = shapeTotal + appTotal;
	SimilarityMatrix m;
	m.options_ = options;
	m.w_.resize(dims);
	for (Eigen::Index k = 0; k < dims; ++k) {
		const double lambda = space.modelVariances[k];
		const double own = lambda / (k < ts ? shapeTotal : appTotal);
		switch (options.weight) {
		case ParameterWeight::None:
			m.w_[k] = 1;
			break;
		case ParameterWeight::ModelShare:
			m.w_[k] = own;
			break;
		case ParameterWeight::JointShare:
			m.w_[k] = lambda / jointTotal;
			break;
		case ParameterWeight::SqrtModelShare:
			m.w_[k] = std::sqrt(own);
			break;
		}
	}

	// P^i: the mean (t_s + t_a) x 5 matrix of each phone, in the chosen units.
	const Eigen::Index cols = samples.cols();
	Eigen::MatrixXd mean = Eigen::MatrixXd::Zero(kPhoneCount, cols);
	Eigen::RowVectorXd colUnit(cols);
	for (Eigen::Index k = 0; k < dims; ++k)
		colUnit.segment(k * L, L).setConstant(unit[k]);
	for (size_t r = 0; r < phones.size(); ++r) {
		const int p = phoneIndex(phones[r]);
		if (p < 0 || p >= kPhoneCount)
			return invalid("observation " + std::to_string(r) + " has no phone");
		mean.row(p) += samples.row(static_cast<Eigen::Index>(r)).cwiseProduct(colUnit);
		++m.counts_[static_cast<size_t>(p)];
	}
	for (int p = 0; p < kPhoneCount; ++p)
		if (m.counts_[static_cast<size_t>(p)] > 0)
			mean.row(p) /= m.counts_[static_cast<size_t>(p)];

	// The area between each observation and its phone's mean: trapezoids over
	// normalised time, the five samples 1/4 apart, |difference| weighted by w_k.
	Eigen::VectorXd area = Eigen::VectorXd::Zero(kPhoneCount);
	for (size_t r = 0; r < phones.size(); ++r) {
		const int p = phoneIndex(phones[r]);
		const auto row = static_cast<Eigen::Index>(r);
		double a = 0;
		for (Eigen::Index k = 0; k < dims; ++k) {
			double sum = 0;
			for (Eigen::Index l = 0; l < L; ++l) {
				const Eigen::Index c = k * L + l;
				const double diff =
				        std::abs(samples(row, c) * unit[k] - mean(p, c));
				sum += (l == 0 || l == L - 1) ? diff / 2 : diff;
			}
			a += m.w_[k] * sum / (L - 1);
		}
		area[p] += a;
	}

	// A phone seen once has no measured variability (its one observation is its
	// mean, area 0), and neither has one whose observations are all identical for
	// the inverse: rather than a v of 0 (a mean shrunk to the origin) or infinity,
	// such phones get the mean v of the phones that were measured.
	std::array<bool, kPhoneCount> measured{};
	double measuredSum = 0;
	int measuredCount = 0;
	for (int p = 0; p < kPhoneCount; ++p) {
		const int n = m.counts_[static_cast<size_t>(p)];
		if (n == 0)
			continue;
		double v = 1;
		bool ok = n >= 2;
		switch (options.variability) {
		case VariabilityWeight::None:
			ok = true;
			break;
		case VariabilityWeight::TotalArea:
			v = area[p];
			break;
		case VariabilityWeight::MeanArea:
			v = area[p] / n;
			break;
		case VariabilityWeight::InverseMeanArea:
			ok = ok && area[p] > 0;
			v = ok ? n / area[p] : 0;
			break;
		}
		m.v_[p] = v;
		measured[static_cast<size_t>(p)] = ok;
		if (ok) {
			measuredSum += v;
			++measuredCount;
		}
	}
	const double neutral =
	        measuredCount > 0 && measuredSum > 0 ? measuredSum / measuredCount : 1;
	int observedPhones = 0;
	double vSum = 0;
	for (int p = 0; p < kPhoneCount; ++p) {
		if (m.counts_[static_cast<size_t>(p)] == 0)
			continue;
		if (!measured[static_cast<size_t>(p)] || !(measuredSum > 0))
			m.v_[p] = neutral;
		vSum += m.v_[p];
		++observedPhones;
	}
	// Proportional: the constant is free; a mean of 1 keeps D in parameter units.
	if (observedPhones > 0)
		m.v_ *= observedPhones / vSum;

	// Eq. (1).
	Eigen::RowVectorXd colWeight(cols);
	for (Eigen::Index k = 0; k < dims; ++k)
		colWeight.segment(k * L, L).setConstant(m.w_[k]);
	for (int i = 0; i < kPhoneCount; ++i) {
		for (int j = i + 1; j < kPhoneCount; ++j) {
			double d = kInf;
			if (m.counts_[static_cast<size_t>(i)] > 0 &&
			    m.counts_[static_cast<size_t>(j)] > 0)
				d = ((m.v_[i] * mean.row(i) - m.v_[j] * mean.row(j))
				             .cwiseProduct(colWeight))
				            .squaredNorm();
			m.d_(i, j) = d;
			m.d_(j, i) = d;
		}
	}
	m.gamma_ = options.gamma > 0 ? options.gamma : m.autoGamma();
	m.updateS();
	return m;
}

Result<SimilarityMatrix> SimilarityMatrix::restore(const Eigen::MatrixXd &distances,
                                                   std::span<const int> counts,
                                                   const Eigen::VectorXd &variability,
                                                   const Eigen::VectorXd &weights, double gamma,
                                                   const SimilarityOptions &options)
{
	auto invalid = [](const std::string &what) {
		return Error{ ErrorCode::InvalidArgument, "similarity matrix: " + what };
	};
	if (distances.rows() != kPhoneCount || distances.cols() != kPhoneCount ||
	    counts.size() != static_cast<size_t>(kPhoneCount) || variability.size() != kPhoneCount)
		return invalid("not a matrix over the " + std::to_string(kPhoneCount) + " phones");
	if (weights.size() == 0 || !weights.allFinite() || !variability.allFinite())
		return invalid("weights are missing or not finite");
	if (!(gamma > 0) || !std::isfinite(gamma))
		return invalid("gamma must be positive");
	if (!(options.autoGammaQuantile > 0 && options.autoGammaQuantile < 1) ||
	    !std::isfinite(options.gamma))
		return invalid("gamma options out of range");
	SimilarityMatrix m;
	m.options_ = options;
	for (int i = 0; i < kPhoneCount; ++i) {
		if (counts[static_cast<size_t>(i)] < 0)
			return invalid("negative observation count");
		m.counts_[static_cast<size_t>(i)] = counts[static_cast<size_t>(i)];
	}
	for (int i = 0; i < kPhoneCount; ++i)
		for (int j = 0; j < kPhoneCount; ++j) {
			const double d = distances(i, j);
			const bool seen = counts[static_cast<size_t>(i)] > 0 &&
			                  counts[static_cast<size_t>(j)] > 0;
			const bool ok = i == j ? d == 0
			                       : (seen ? std::isfinite(d) && d >= 0 : d == kInf) &&
			                                 d == distances(j, i);
			if (!ok)
				return invalid("distance " + std::to_string(i) + "," +
				               std::to_string(j) + " is inconsistent");
		}
	m.d_ = distances;
	m.v_ = variability;
	m.w_ = weights;
	m.gamma_ = gamma;
	m.updateS();
	return m;
}

void SimilarityMatrix::updateS()
{
	// Eq. (2); 0 for unobserved phones (set explicitly: Eigen's vectorised exp is
	// not exact at -infinity).
	s_ = (-gamma_ * d_.array()).exp().matrix();
	for (Eigen::Index i = 0; i < s_.rows(); ++i)
		for (Eigen::Index j = 0; j < s_.cols(); ++j)
			if (std::isinf(d_(i, j)))
				s_(i, j) = 0;
	s_.diagonal().setOnes();
}

void SimilarityMatrix::setGamma(double gamma)
{
	options_.gamma = gamma > 0 && std::isfinite(gamma) ? gamma : 0;
	gamma_ = options_.gamma > 0 ? options_.gamma : autoGamma();
	updateS();
}

double SimilarityMatrix::autoGamma() const
{
	std::vector<double> d;
	for (int i = 0; i < kPhoneCount; ++i)
		for (int j = i + 1; j < kPhoneCount; ++j)
			if (std::isfinite(d_(i, j)))
				d.push_back(d_(i, j));
	if (d.empty())
		return 1;
	std::sort(d.begin(), d.end());
	// Linear interpolation between order statistics (the usual quantile definition).
	const double pos = options_.autoGammaQuantile * static_cast<double>(d.size() - 1);
	const auto lo = static_cast<size_t>(std::floor(pos));
	const size_t hi = std::min(lo + 1, d.size() - 1);
	const double q = d[lo] + (d[hi] - d[lo]) * (pos - static_cast<double>(lo));
	return q > 0 ? std::log(2.0) / q : 1;
}

std::vector<RankedPhone> SimilarityMatrix::mostSimilar(Phone phone, int k) const
{
	std::vector<RankedPhone> out;
	const int i = phoneIndex(phone);
	if (!observed(phone) || k <= 0)
		return out;
	for (Phone p : allPhones())
		if (p != phone && observed(p))
			out.push_back({ p, s_(i, phoneIndex(p)) });
	std::stable_sort(out.begin(), out.end(), [](const RankedPhone &a, const RankedPhone &b) {
		return a.similarity > b.similarity;
	});
	if (out.size() > static_cast<size_t>(k))
		out.resize(static_cast<size_t>(k));
	return out;
}

} // namespace th
