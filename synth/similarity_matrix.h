#pragma once

// The phoneme similarity matrix of Section 4.2, over the whole phone set (the 39
// ARPAbet phones and sil, synth/speech/phone_set.h).
//
// Every observation of a phone is its (b_s, b_a) trajectory sampled at five
// equidistant points over its duration: a (t_s + t_a) x 5 matrix. P^i is the mean
// of those matrices for phone i, and
//
//   D_ij = sum_k sum_l [ (v_i P^i_kl - v_j P^j_kl) w_k ]^2           Eq. (1)
//   S_ij = exp(-gamma D_ij)                                          Eq. (2)
//
// with v_i the context-variability weight of phone i (proportional to the area
// between its mean trajectory and all its observed trajectories) and w_k the
// significance of parameter k (proportional to the variance its principal
// component captures). The choices the paper leaves open (units, how v is
// normalised, gamma) are options here; the defaults and the reasons for them are
// in similarity_matrix.cpp.

#include <array>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "platform/error.h"
#include "synth/speech/phone_set.h"

namespace th {

// Section 4.2 (after [1]): samples per observation.
constexpr int kSimilaritySamples = 5;

// What one parameter is measured in before Eq. (1).
enum class ParameterUnits {
	Raw,          // b_s and b_a as the models produce them (different units!)
	ModelStdDev,  // b_k / sqrt(lambda_k): lambda_k the model's eigenvalue of k
	CorpusStdDev, // b_k / (standard deviation of b_k over every frame of the codebook)
};

// w_k of Eq. (1).
enum class ParameterWeight {
	None,           // w_k = 1
	ModelShare,     // lambda_k / (sum of lambda over k's own model: shape or appearance)
	JointShare,     // lambda_k / (sum of lambda over both models, as if one PCA)
	SqrtModelShare, // sqrt of ModelShare: Eq. (1) squares w_k, so this weights
	                // the squared distance by the variance share itself
};

// v_i of Eq. (1).
enum class VariabilityWeight {
	None,            // v_i = 1
	TotalArea,       // the paper's text, literally: the total area between the mean and
	                 // all observed trajectories of i (grows with the number of observations)
	MeanArea,        // the same area per observation
	InverseMeanArea, // 1 / MeanArea: a phone the context changes a lot is less reliable
};

struct SimilarityOptions {
	ParameterUnits units = ParameterUnits::ModelStdDev;
	ParameterWeight weight = ParameterWeight::ModelShare;
	// MeanArea, not the paper's literal TotalArea: see similarity_matrix.cpp for why.
	VariabilityWeight variability = VariabilityWeight::MeanArea;
	// gamma of Eq. (2); <= 0 picks it from the data (see autoGamma()).
	double gamma = 0;
	// The automatic gamma maps this quantile of the off-diagonal distances between
	// observed phones to a similarity of 0.5.
	double autoGammaQuantile = 0.5;
};

const char *parameterUnitsName(ParameterUnits u);
const char *parameterWeightName(ParameterWeight w);
const char *variabilityWeightName(VariabilityWeight v);
// Parse the names above ("model-stddev", "model-share", "total-area", ...);
// InvalidArgument naming the valid choices otherwise.
Result<ParameterUnits> parseParameterUnits(std::string_view name);
Result<ParameterWeight> parseParameterWeight(std::string_view name);
Result<VariabilityWeight> parseVariabilityWeight(std::string_view name);

// The face space the observations live in: what units and weights derive from.
struct ParameterSpace {
	int shapeParams = 0;            // t_s
	int appearanceParams = 0;       // t_a
	Eigen::VectorXd modelVariances; // t_s + t_a: shape eigenvalues, then appearance
	Eigen::VectorXd corpusStdDev;   // t_s + t_a: over every frame of the codebook
	int dims() const { return shapeParams + appearanceParams; }
};

struct RankedPhone {
	Phone phone;
	double similarity;
};

class SimilarityMatrix
{
public:
	// Nothing observed: S is the identity, D is infinite off the diagonal.
	SimilarityMatrix();

	// Eq. (1) and (2) from every observation. `samples` has one row per
	// observation, dims * kSimilaritySamples columns, parameter-major in raw
	// parameter units (column k * 5 + l is parameter k at sample l); phones[r] is
	// the phone of row r. InvalidArgument for mismatched sizes, non-finite samples
	// or non-positive variances.
	static Result<SimilarityMatrix> compute(std::span<const Phone> phones,
	                                        const Eigen::Ref<const Eigen::MatrixXd> &samples,
	                                        const ParameterSpace &space,
	                                        const SimilarityOptions &options = {});

	// Restores a stored matrix (codebook file): D (kPhoneCount^2, +inf where
	// unobserved), observation counts, v, w and the gamma that was used. S is
	// recomputed from D by Eq. (2). InvalidArgument if the sizes or values are not
	// those of a matrix compute() could have made.
	static Result<SimilarityMatrix> restore(const Eigen::MatrixXd &distances,
	                                        std::span<const int> counts,
	                                        const Eigen::VectorXd &variability,
	                                        const Eigen::VectorXd &weights, double gamma,
	                                        const SimilarityOptions &options);

	// S_ij of Eq. (2): 1 on the diagonal; 0 between an unobserved phone and any other.
	double S(Phone i, Phone j) const { return s_(phoneIndex(i), phoneIndex(j)); }
	double S(int i, int j) const { return s_(i, j); }
	// D_ij of Eq. (1); +infinity where either phone is unobserved (0 on the diagonal).
	double D(Phone i, Phone j) const { return d_(phoneIndex(i), phoneIndex(j)); }
	double D(int i, int j) const { return d_(i, j); }
	const Eigen::MatrixXd &similarities() const { return s_; } // kPhoneCount^2
	const Eigen::MatrixXd &distances() const { return d_; }    // kPhoneCount^2

	// Observations of each phone that went into P^i, and whether there were any.
	int observations(Phone p) const { return counts_[static_cast<size_t>(phoneIndex(p))]; }
	bool observed(Phone p) const { return observations(p) > 0; }
	std::span<const int> counts() const { return counts_; }

	// The k observed phones most similar to `phone` (itself excluded), best first;
	// ties by phone index. Empty for an unobserved phone.
	std::vector<RankedPhone> mostSimilar(Phone phone, int k) const;

	// Recomputes S by Eq. (2) with another gamma (<= 0: automatic).
	void setGamma(double gamma);
	double gamma() const { return gamma_; }
	// The gamma options.autoGammaQuantile would pick for these distances
	// (1 if fewer than two phones are observed).
	double autoGamma() const;

	const Eigen::VectorXd &variability() const
	{
		return v_;
	}                                                     // v_i, kPhoneCount (0: unobserved)
	const Eigen::VectorXd &weights() const { return w_; } // w_k, dims
	const SimilarityOptions &options() const { return options_; }

private:
	void updateS();

	SimilarityOptions options_;
	std::array<int, kPhoneCount> counts_{};
	Eigen::MatrixXd d_;
	Eigen::MatrixXd s_;
	Eigen::VectorXd v_;
	Eigen::VectorXd w_;
	double gamma_ = 1;
};

} // namespace th
