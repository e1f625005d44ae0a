#include "tracking/alternating_ic.h"

namespace th {

AlternatingInverseCompositional::AlternatingInverseCompositional(const ShapeModel &shape,
                                                                 const FitLevel &level)
        : ProjectOutInverseCompositional(shape, level), ldlt_(sdpoT_.rows())
{
	const Eigen::Index np = sdpoT_.rows();
	const Eigen::Index npix = sdpoT_.cols();
	const Eigen::Index m = apo_.cols();
	const Eigen::Index size = npix * np;
	// The steepest-descent images are linear in the appearance, so those of
	// A0 + A c are those of A0 plus c_k times those of each basis image.
	meanSd_ = Eigen::Map<const Eigen::VectorXf>(steepestDescent(a0_).data(), size);
	appearanceSd_.resize(size, m);
	for (Eigen::Index k = 0; k < m; ++k) {
		const Eigen::VectorXf column = apo_.col(k);
		appearanceSd_.col(k) =
		        Eigen::Map<const Eigen::VectorXf>(steepestDescent(column).data(), size);
	}
	jacobian_.resize(size);
	projection_.resize(m, np);
	jacobianPo_.resize(npix, np);
	hessianF_.resize(np, np);
	gradientF_.resize(np);
	hessian_.resize(np, np);
	gradient_.resize(np);
}

bool AlternatingInverseCompositional::step(Eigen::VectorXd &dp)
{
	const Eigen::Index np = sdpoT_.rows();
	const Eigen::Index npix = sdpoT_.cols();
	// The appearance given the shape: c = A^T (I(W) - A0).
	error_ = warped_ - a0_;
	coeff_.noalias() = apo_.transpose() * error_;
	// J(c) = J_0 + Σ c_k J_k, then J_po = J - A (A^T J).
	jacobian_ = meanSd_;
	jacobian_.noalias() += appearanceSd_ * coeff_;
	const Eigen::Map<const Eigen::MatrixXf> j(jacobian_.data(), npix, np);
	projection_.noalias() = apo_.transpose() * j;
	jacobianPo_ = j;
	jacobianPo_.noalias() -= apo_ * projection_;
	hessianF_.noalias() = jacobianPo_.transpose() * jacobianPo_;
	// J_po is orthogonal to A, so J_po^T (I(W) - A0) = J_po^T (I(W) - A0 - A c).
	gradientF_.noalias() = jacobianPo_.transpose() * error_;
	hessian_ = hessianF_.cast<double>();
	gradient_ = gradientF_.cast<double>();
	return solveStep(ldlt_, hessian_, gradient_, dp);
}

} // namespace th
