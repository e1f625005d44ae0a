#include "tracking/pca.h"

#include <Eigen/Eigenvalues>

namespace th {

Result<PcaBasis> computePca(const Eigen::MatrixXd &samples, const PcaOptions &options)
{
	const Eigen::Index d = samples.rows(), n = samples.cols();
	if (n < 2 || d < 1)
		return Error{ ErrorCode::InvalidArgument,
			      "PCA needs at least two samples, got " + std::to_string(n) };
	if (options.varianceShare <= 0 || options.varianceShare > 1)
		return Error{ ErrorCode::InvalidArgument, "the variance share must be in (0, 1]" };

	PcaBasis pca;
	pca.mean = samples.rowwise().mean();
	const Eigen::MatrixXd centred = samples.colwise() - pca.mean;
	const double denom = static_cast<double>(n - 1);

	Eigen::VectorXd values;
	Eigen::MatrixXd vectors;
	if (d <= n) {
		Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(centred * centred.transpose() /
		                                                   denom);
		values = eig.eigenvalues().reverse();
		vectors = eig.eigenvectors().rowwise().reverse();
	} else {
		// Gram trick: X^T X v = l v  =>  X X^T (X v) = l (X v).
		Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(centred.transpose() * centred /
		                                                   denom);
		values = eig.eigenvalues().reverse();
		vectors = centred * eig.eigenvectors().rowwise().reverse();
		for (Eigen::Index k = 0; k < vectors.cols(); ++k) {
			const double norm = vectors.col(k).norm();
			if (norm > 0)
				vectors.col(k) /= norm;
		}
	}
	values = values.cwiseMax(0.0);
	pca.totalVariance = values.sum();
	// Identical samples still leave rounding noise (around 1e-32 of their energy) in
	// the covariance; PCA of that would return a random direction as a "mode".
	const double energy = samples.squaredNorm() / static_cast<double>(n);
	if (pca.totalVariance <= 1e-20 * energy)
		return Error{ ErrorCode::InvalidArgument, "PCA: the samples do not vary" };

	// Components with (numerically) zero variance carry no information: never keep them.
	Eigen::Index keep = 0;
	double acc = 0;
	const Eigen::Index limit = std::min<Eigen::Index>(values.size(), n - 1);
	while (keep < limit && acc < options.varianceShare * pca.totalVariance &&
	       values[keep] > 1e-12 * pca.totalVariance) {
		acc += values[keep];
		++keep;
	}
	if (options.maxComponents > 0)
		keep = std::min<Eigen::Index>(keep, options.maxComponents);
	keep = std::max<Eigen::Index>(keep, 1);
	pca.components = vectors.leftCols(keep);
	pca.variances = values.head(keep);
	return pca;
}

} // namespace th
