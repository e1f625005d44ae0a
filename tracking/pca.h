#pragma once

// Principal component analysis, shared by the shape and appearance models
// (Section 3). Eigen does the linear algebra; what is ours is only the choice of
// decomposition: with far more dimensions than samples (40,000 pixels, 30 frames)
// the eigenvectors come from the small Gram matrix.

#include <Eigen/Core>

#include "platform/error.h"

namespace th {

struct PcaBasis {
	Eigen::VectorXd mean;       // d
	Eigen::MatrixXd components; // d x k, orthonormal columns, by decreasing variance
	Eigen::VectorXd variances;  // k eigenvalues of the covariance
	double totalVariance = 0;   // trace of the covariance
};

struct PcaOptions {
	double varianceShare = 0.95; // keep the fewest components explaining this share
	int maxComponents = 0;       // 0: no limit
};

// `samples` holds one observation per column (d x n, n >= 2).
Result<PcaBasis> computePca(const Eigen::MatrixXd &samples, const PcaOptions &options);

} // namespace th
