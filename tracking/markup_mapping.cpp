#include "tracking/markup_mapping.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include <Eigen/Cholesky>
#include <nlohmann/json.hpp>

namespace th {

Result<MarkupMapping> MarkupMapping::learn(const std::vector<ShapeVector> &predicted,
                                           const std::vector<ShapeVector> &truth)
{
	if (predicted.size() != truth.size())
		return Error{ ErrorCode::InvalidArgument,
			      "markup mapping: " + std::to_string(predicted.size()) +
			              " predicted shapes for " + std::to_string(truth.size()) +
			              " labelled ones" };
	if (predicted.size() < 3)
		return Error{ ErrorCode::InvalidArgument,
			      "markup mapping: needs 3 frames or more, got " +
			              std::to_string(predicted.size()) };
	const Eigen::Index ns = predicted.front().size() / 2, nt = truth.front().size() / 2;
	if (ns < kNeighbours || nt < 1)
		return Error{ ErrorCode::InvalidArgument, "markup mapping: too few points" };
	for (size_t f = 0; f < predicted.size(); ++f)
		if (predicted[f].size() != 2 * ns || truth[f].size() != 2 * nt ||
		    !predicted[f].allFinite() || !truth[f].allFinite())
			return Error{ ErrorCode::InvalidArgument,
				      "markup mapping: frame " + std::to_string(f) +
				              " has shapes of another size, or not finite" };

	// Neighbours are chosen on the mean face, each frame brought onto the
	// first by the similarity that maps its predicted points there (summed:
	// the ranking of distances does not need the division).
	ShapeVector sumSource = ShapeVector::Zero(2 * ns), sumTarget = ShapeVector::Zero(2 * nt);
	for (size_t f = 0; f < predicted.size(); ++f) {
		const SimilarityTransform s = alignSimilarity(predicted[f], predicted.front());
		ShapeVector a(2 * ns), b(2 * nt);
		s.apply(predicted[f].data(), a.data(), static_cast<int>(ns));
		s.apply(truth[f].data(), b.data(), static_cast<int>(nt));
		sumSource += a;
		sumTarget += b;
	}

	MarkupMapping m;
	m.sourcePoints_ = static_cast<int>(ns);
	m.frames_ = static_cast<int>(predicted.size());
	const auto frames = static_cast<Eigen::Index>(predicted.size());
	std::vector<int> order(static_cast<size_t>(ns));
	for (Eigen::Index i = 0; i < nt; ++i) {
		std::iota(order.begin(), order.end(), 0);
		auto dist = [&](int j) {
			return std::hypot(sumSource[2 * j] - sumTarget[2 * i],
			                  sumSource[2 * j + 1] - sumTarget[2 * i + 1]);
		};
		std::partial_sort(order.begin(), order.begin() + kNeighbours, order.end(),
		                  [&](int a, int b) { return dist(a) < dist(b); });
		std::array<int, kNeighbours> idx{};
		std::copy_n(order.begin(), kNeighbours, idx.begin());
		// With w_K = 1 - Σ_{k<K} w_k: t - p_K = Σ_{k<K} w_k (p_k - p_K), x and y
		// of every frame, ridge-regularised towards the nearest point alone so
		// that a neighbour the frames cannot tell apart gets no weight.
		constexpr int free = kNeighbours - 1;
		Eigen::MatrixXd a(2 * frames, free);
		Eigen::VectorXd rhs(2 * frames);
		for (Eigen::Index f = 0; f < frames; ++f) {
			const ShapeVector &p = predicted[static_cast<size_t>(f)];
			const ShapeVector &t = truth[static_cast<size_t>(f)];
			const int last = idx[free];
			for (int c = 0; c < 2; ++c) {
				for (int k = 0; k < free; ++k)
					a(2 * f + c, k) = p[2 * idx[static_cast<size_t>(k)] + c] -
					                  p[2 * last + c];
				rhs[2 * f + c] = t[2 * i + c] - p[2 * last + c];
			}
		}
		// The prior: w = (1, 0, 0, 0), i.e. the free weights at (1, 0, 0).
		Eigen::VectorXd prior = Eigen::VectorXd::Zero(free);
		prior[0] = 1;
		const double lambda = 1e-6 * std::max(1e-12, a.squaredNorm() / free);
		Eigen::MatrixXd h = a.transpose() * a;
		h.diagonal().array() += lambda;
		const Eigen::VectorXd w = h.ldlt().solve(a.transpose() * rhs + lambda * prior);
		std::array<double, kNeighbours> weights{};
		double sum = 0;
		for (int k = 0; k < free; ++k) {
			weights[static_cast<size_t>(k)] = w[k];
			sum += w[k];
		}
		weights[free] = 1 - sum;
		if (!w.allFinite())
			return Error{ ErrorCode::InvalidArgument,
				      "markup mapping: point " + std::to_string(i) +
				              " cannot be placed from the predictor's points" };
		m.points_.push_back(idx);
		m.weights_.push_back(weights);
	}
	return m;
}

ShapeVector MarkupMapping::apply(const ShapeVector &predicted) const
{
	if (predicted.size() != 2 * sourcePoints_)
		return {};
	ShapeVector out(2 * static_cast<Eigen::Index>(points_.size()));
	for (size_t i = 0; i < points_.size(); ++i) {
		double x = 0, y = 0;
		for (int k = 0; k < kNeighbours; ++k) {
			const int j = points_[i][static_cast<size_t>(k)];
			const double w = weights_[i][static_cast<size_t>(k)];
			x += w * predicted[2 * j];
			y += w * predicted[2 * j + 1];
		}
		out[2 * static_cast<Eigen::Index>(i)] = x;
		out[2 * static_cast<Eigen::Index>(i) + 1] = y;
	}
	return out;
}

nlohmann::json MarkupMapping::toJson() const
{
	nlohmann::json points = nlohmann::json::array(), weights = nlohmann::json::array();
	for (size_t i = 0; i < points_.size(); ++i) {
		points.push_back(points_[i]);
		weights.push_back(weights_[i]);
	}
	return { { "source_points", sourcePoints_ },
		 { "frames", frames_ },
		 { "points", points },
		 { "weights", weights } };
}

Result<MarkupMapping> MarkupMapping::fromJson(const nlohmann::json &j)
{
	auto bad = [](const std::string &what) {
		return Error{ ErrorCode::Corrupt, "predictor mapping: " + what };
	};
	if (!j.is_object() || !j.contains("source_points") || !j.contains("points") ||
	    !j.contains("weights") || !j["source_points"].is_number_integer() ||
	    !j["points"].is_array() || !j["weights"].is_array())
		return bad("missing or mistyped fields");
	// Integers are read wide and range-checked before narrowing: a file may
	// hold any number.
	auto count = [](const nlohmann::json &v, int64_t lo, int64_t hi, int &out) {
		if (!v.is_number_integer())
			return false;
		const int64_t n = v.get<int64_t>();
		if (n < lo || n > hi)
			return false;
		out = static_cast<int>(n);
		return true;
	};
	MarkupMapping m;
	if (!count(j["source_points"], kNeighbours, 10000, m.sourcePoints_))
		return bad("the source point count is not an integer in [" +
		           std::to_string(kNeighbours) + ", 10000]");
	if (j.contains("frames") && !count(j["frames"], 0, 1000000, m.frames_))
		return bad("the frame count is not an integer in [0, 1000000]");
	const nlohmann::json &points = j["points"], &weights = j["weights"];
	if (points.size() != weights.size() || points.empty() || points.size() > 10000)
		return bad("points and weights differ in count, or there are none");
	for (size_t i = 0; i < points.size(); ++i) {
		if (!points[i].is_array() || !weights[i].is_array() ||
		    points[i].size() != kNeighbours || weights[i].size() != kNeighbours)
			return bad("point " + std::to_string(i) + " has no " +
			           std::to_string(kNeighbours) + " neighbours");
		std::array<int, kNeighbours> idx{};
		std::array<double, kNeighbours> w{};
		double sum = 0;
		for (size_t k = 0; k < kNeighbours; ++k) {
			// An affine combination of neighbours has modest weights; one of
			// thousands would throw the start shape off the image.
			if (!count(points[i][k], 0, m.sourcePoints_ - 1, idx[k]) ||
			    !weights[i][k].is_number())
				return bad("point " + std::to_string(i) +
				           ": index or weight mistyped or "
				           "out of range");
			w[k] = weights[i][k].get<double>();
			if (!std::isfinite(w[k]) || std::abs(w[k]) > 1000)
				return bad("point " + std::to_string(i) + ": weight out of range");
			sum += w[k];
		}
		if (std::abs(sum - 1) > 1e-6)
			return bad("point " + std::to_string(i) + ": weights do not sum to 1");
		m.points_.push_back(idx);
		m.weights_.push_back(w);
	}
	return m;
}

} // namespace th
