#pragma once

// Pearson's and Spearman's correlation of two series, for the evaluations that
// ask whether one figure follows another (the tracker's confidence and its
// error, a blendshape and the motion it stands for).

#include <span>
#include <vector>

namespace th {

// r of `x` with `y` (the same length); NaN for fewer than 3 values or a
// constant series.
double pearsonCorrelation(std::span<const double> x, std::span<const double> y);

// Ranks from 1, ties given their mean rank.
std::vector<double> ranks(std::span<const double> v);

// Pearson's r of the ranks.
double spearmanCorrelation(std::span<const double> x, std::span<const double> y);

} // namespace th
