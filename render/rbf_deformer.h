#pragma once

// Eqs. (4)-(5) of Section 5.1: the constrained vertices move by their landmarks'
// displacements, every other face vertex by the radial basis function
// interpolant f(p) = sum_i c_i phi(|p - p_i|), phi(r) = exp(-r / sigma), whose
// coefficients are Phi^-1 u. Phi is factorised once per mesh, and each
// interpolated vertex's row a_v = [phi(|p_v - p_j|)]_j Phi^-1 is precomputed, so
// a frame's deformation is one (M x N) x (N x 3) matrix product. Vertices that are
// not face never move.
//
// Normals are not deformed here: the displacements are in-plane (z = 0, the shape
// model has no depth), so the rest normals stay a fair approximation; a renderer
// that lights the face should recompute them from the deformed positions with
// computeVertexNormals() (render/avatar_mesh.h), which is allocation-free and costs
// about as much as the deformation.

#include <cstdint>
#include <vector>

#include "platform/error.h"
#include "render/avatar_binding.h"
#include "render/avatar_mesh.h"

namespace th {

struct RbfOptions {
	// phi's fall-off distance in mesh units; <= 0: the paper's 64 reference
	// pixels through the binding's (or the given) mesh units per pixel.
	double sigma = 0;
	// Added to Phi's diagonal, relative to it (phi(0) = 1), against
	// ill-conditioning when constrained vertices lie close together.
	double regularisation = 1e-6;
};

class RbfDeformer
{
public:
	RbfDeformer() = default;

	static Result<RbfDeformer> create(const AvatarMesh &mesh, const AvatarBinding &binding,
	                                  const RbfOptions &options = {});
	// Without a binding: `meshUnitsPerPixel` converts the default sigma.
	static Result<RbfDeformer> create(const AvatarMesh &mesh, double meshUnitsPerPixel,
	                                  const RbfOptions &options = {});

	size_t numVertices() const { return rest_.size() / 3; }
	int numConstrained() const { return static_cast<int>(constrained_.size()); }
	// The unconstrained face vertices, in the order of the weight rows.
	const std::vector<uint32_t> &interpolatedVertices() const { return interpolated_; }
	double sigma() const { return sigma_; }

	// `displacements`: N x 3 floats (AvatarBinding::displacements); `positions`:
	// numVertices() x 3 floats, written whole. Allocates nothing; safe to call
	// from several threads at once.
	void deform(const float *displacements, float *positions) const;

private:
	std::vector<float> rest_;            // p^(0), numVertices x 3
	std::vector<uint32_t> constrained_;  // vertex of landmark i
	std::vector<uint32_t> interpolated_; // unconstrained face vertices
	std::vector<float> weights_;         // a_v rows: interpolated_.size() x N, row-major
	double sigma_ = 0;
};

} // namespace th
