#include "synth/trajectory_metrics.h"

#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

namespace th {

ParameterScores compareParameters(const Eigen::Ref<const Eigen::MatrixXd> &reference,
                                  const Eigen::Ref<const Eigen::MatrixXd> &test,
                                  const Eigen::Ref<const Eigen::VectorXd> &scale)
{
	assert(reference.rows() == test.rows() && reference.cols() == test.cols());
	assert(scale.size() == reference.cols() && reference.rows() > 0);
	const Eigen::Index cols = reference.cols();
	const double n = static_cast<double>(reference.rows());
	ParameterScores s;
	s.rmse.resize(cols);
	s.r.resize(cols);
	s.gvRatio.resize(cols);
	for (Eigen::Index c = 0; c < cols; ++c) {
		const Eigen::ArrayXd x = reference.col(c).array();
		const Eigen::ArrayXd y = test.col(c).array();
		s.rmse[c] = std::sqrt((x - y).square().sum() / n) / scale[c];
		const Eigen::ArrayXd dx = x - x.mean();
		const Eigen::ArrayXd dy = y - y.mean();
		const double vx = dx.square().sum(), vy = dy.square().sum();
		s.r[c] = vx > 0 && vy > 0 ? (dx * dy).sum() / std::sqrt(vx * vy) : 0.0;
		s.gvRatio[c] = vx > 0 ? vy / vx : std::numeric_limits<double>::quiet_NaN();
	}
	return s;
}

double dtwCost(const Eigen::Ref<const Eigen::MatrixXd> &a,
               const Eigen::Ref<const Eigen::MatrixXd> &b)
{
	assert(a.cols() == b.cols() && a.rows() > 0 && b.rows() > 0);
	const Eigen::Index n = a.rows(), m = b.rows();
	constexpr double inf = std::numeric_limits<double>::infinity();
	// Two rows of the cumulative cost and of the path length that reaches it.
	std::vector<double> prevCost(static_cast<size_t>(m), inf), cost(static_cast<size_t>(m));
	std::vector<double> prevLen(static_cast<size_t>(m), 0), len(static_cast<size_t>(m));
	for (Eigen::Index i = 0; i < n; ++i) {
		for (Eigen::Index j = 0; j < m; ++j) {
			const double d = (a.row(i) - b.row(j)).norm();
			const size_t J = static_cast<size_t>(j);
			if (i == 0 && j == 0) {
				cost[J] = d;
				len[J] = 1;
				continue;
			}
			double best = inf, bestLen = 0;
			auto consider = [&](double c, double l) {
				if (c < best) {
					best = c;
					bestLen = l;
				}
			};
			if (i > 0 && j > 0)
				consider(prevCost[J - 1], prevLen[J - 1]);
			if (i > 0)
				consider(prevCost[J], prevLen[J]);
			if (j > 0)
				consider(cost[J - 1], len[J - 1]);
			cost[J] = best + d;
			len[J] = bestLen + 1;
		}
		std::swap(cost, prevCost);
		std::swap(len, prevLen);
	}
	return prevCost.back() / prevLen.back();
}

double finiteMean(const Eigen::Ref<const Eigen::VectorXd> &v)
{
	double s = 0;
	int n = 0;
	for (double x : v)
		if (std::isfinite(x)) {
			s += x;
			++n;
		}
	return n ? s / n : std::numeric_limits<double>::quiet_NaN();
}

} // namespace th
