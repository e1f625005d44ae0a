#pragma once

// How close a synthetic trajectory is to an original one (`eval synth`): per
// parameter RMSE, Pearson correlation and global-variance ratio, and a
// length-normalised dynamic time warping cost. Both trajectories are frames x
// parameters on the same frame times.

#include <Eigen/Core>

namespace th {

struct ParameterScores {
	Eigen::VectorXd rmse;    // per column, divided by the column's `scale`
	Eigen::VectorXd r;       // Pearson correlation (0 where either column is constant)
	Eigen::VectorXd gvRatio; // var(test) / var(reference) (NaN where the reference is constant)
};

// Columns of `reference` and `test` (same size, at least one row) compared one by
// one; `scale` (one per column, positive) is the unit of the RMSE, e.g. each
// parameter's standard deviation over the corpus.
ParameterScores compareParameters(const Eigen::Ref<const Eigen::MatrixXd> &reference,
                                  const Eigen::Ref<const Eigen::MatrixXd> &test,
                                  const Eigen::Ref<const Eigen::VectorXd> &scale);

// The mean of the finite values of `v` (NaN when there are none): a figure
// averaged over parameters or takes where some have no value.
double finiteMean(const Eigen::Ref<const Eigen::VectorXd> &v);

// Dynamic time warping between the rows of `a` and `b` (same columns, any number
// of rows >= 1), Euclidean distance between rows, steps (1,0), (0,1), (1,1): the
// cost of the cheapest alignment divided by the number of cells on its path, so a
// mean distance per aligned frame pair. 0 for identical sequences.
double dtwCost(const Eigen::Ref<const Eigen::MatrixXd> &a,
               const Eigen::Ref<const Eigen::MatrixXd> &b);

} // namespace th
