#include "platform/correlation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace th {

double pearsonCorrelation(std::span<const double> x, std::span<const double> y)
{
	const size_t n = x.size();
	if (n < 3 || y.size() != n)
		return std::numeric_limits<double>::quiet_NaN();
	double mx = 0, my = 0;
	for (size_t i = 0; i < n; ++i) {
		mx += x[i];
		my += y[i];
	}
	mx /= static_cast<double>(n);
	my /= static_cast<double>(n);
	double sxy = 0, sxx = 0, syy = 0;
	for (size_t i = 0; i < n; ++i) {
		sxy += (x[i] - mx) * (y[i] - my);
		sxx += (x[i] - mx) * (x[i] - mx);
		syy += (y[i] - my) * (y[i] - my);
	}
	return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy)
	                          : std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> ranks(std::span<const double> v)
{
	std::vector<size_t> order(v.size());
	std::iota(order.begin(), order.end(), size_t{ 0 });
	std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
	std::vector<double> out(v.size());
	for (size_t i = 0; i < order.size();) {
		size_t j = i;
		while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]])
			++j;
		const double rank = 0.5 * static_cast<double>(i + j) + 1;
		for (size_t k = i; k <= j; ++k)
			out[order[k]] = rank;
		i = j + 1;
	}
	return out;
}

double spearmanCorrelation(std::span<const double> x, std::span<const double> y)
{
	return pearsonCorrelation(ranks(x), ranks(y));
}

} // namespace th
