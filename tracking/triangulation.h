#pragma once

// The triangle mesh over a shape's landmarks that the piecewise affine warp uses:
// Delaunay on the mean shape by default, or supplied by the caller.

#include <array>
#include <vector>

#include "platform/error.h"
#include "tracking/similarity_transform.h"

namespace th {

class Triangulation
{
public:
	using Triangle = std::array<int, 3>;

	Triangulation() = default;

	// Subdiv2D can leave out thin triangles on the convex hull (nearly
	// collinear points on it; triangulation.cpp says why). Mend fills each gap
	// between the mesh's boundary and the hull with a fan of triangles, so the
	// mesh covers the hull. A face model's warp leaves them (its triangulation
	// is stored in every model and sets the size of its appearance vectors).
	enum class HullGaps { Leave, Mend };

	// Delaunay triangulation of the points of `shape` (OpenCV's Subdiv2D).
	static Result<Triangulation> delaunay(const ShapeVector &shape,
	                                      HullGaps gaps = HullGaps::Leave);
	// Checks indices against `numPoints`, drops nothing; rejects degenerate triangles.
	static Result<Triangulation> fromTriangles(std::vector<Triangle> triangles, int numPoints);

	// Adds the triangles the mesh lacks between its boundary and the convex
	// hull of `shape`'s points (see HullGaps).
	void mendHullGaps(const ShapeVector &shape);

	const std::vector<Triangle> &triangles() const { return triangles_; }
	size_t size() const { return triangles_.size(); }

private:
	std::vector<Triangle> triangles_;
};

} // namespace th
