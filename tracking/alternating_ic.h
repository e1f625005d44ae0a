#pragma once

// Alternating inverse compositional AAM fitting (Tzimiropoulos and Pantic,
// "Optimization problems for fast AAM fitting in-the-wild", ICCV 2013; menpofit's
// AlternatingInverseCompositional). Each iteration first solves for the
// appearance given the shape, c = A^T (I(W(x; p)) - A0), and then takes the
// shape step with the Jacobian of that reconstructed template, A0 + A c, with
// the appearance subspace projected out:
//
//   J(c) = ∇(A0 + A c) ∂W/∂p = J_0 + Σ_k c_k J_k,
//   Δp = (J_po^T J_po)^-1 J_po^T (I(W) - A0),   J_po = (I - A A^T) J(c).
//
// Project-out uses the mean's gradient alone, J_0, so its fixed point is where
// the mean's gradient sees no error; on a face far from the mean (a laugh, closed
// eyes) that is not the minimum of the fitting error. Here the fixed point is a
// stationary point of min over (p, c) of |I(W(p)) - A0 - A c|^2. The price is
// that J and the Hessian are rebuilt each iteration: one (pixels·params x m)
// product, two (pixels x params x m) products, the (params x pixels x params)
// Hessian and one (params x params) solve, into buffers sized when the
// algorithm is built. (Eigen's products may take blocking scratch from the
// heap on large models; this algorithm's iterations were not checked for
// allocations, as project-out's are.)

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "tracking/project_out_ic.h"

namespace th {

class AlternatingInverseCompositional : public ProjectOutInverseCompositional
{
public:
	// Borrows `shape` and `level`, which must outlive the algorithm.
	AlternatingInverseCompositional(const ShapeModel &shape, const FitLevel &level);

	const char *name() const override { return "alternating inverse compositional"; }

protected:
	bool step(Eigen::VectorXd &dp) override;

private:
	// vec(J_0), and vec(J_k) for each column k of the projected-out basis A
	// (the grey appearance modes, then gain and bias), as columns: column-major
	// pixels x params images, flattened.
	Eigen::VectorXf meanSd_;
	Eigen::MatrixXf appearanceSd_;

	// Per-iteration buffers.
	Eigen::VectorXf jacobian_;   // vec(J(c))
	Eigen::MatrixXf projection_; // A^T J(c): m x params
	Eigen::MatrixXf jacobianPo_; // J_po: pixels x params
	Eigen::MatrixXf hessianF_;   // J_po^T J_po
	Eigen::VectorXf gradientF_;  // J_po^T (I(W) - A0)
	Eigen::MatrixXd hessian_;
	Eigen::VectorXd gradient_;
	Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

} // namespace th
