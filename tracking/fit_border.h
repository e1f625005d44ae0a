#pragma once

// A ring of points just outside the face's outline, added to the fitter's mesh
// only, so that its grey-level models see the edge of the face against what
// lies beyond it.
//
// The mesh of Section 3 ends at the outermost landmarks. Inside the outline of
// the jaw the skin is nearly uniform, so nothing in the reference frame says
// where the chin ends: on FGNET's protocol the outline's points carried a
// third of the tracking error, the chin the most (docs/tracking.md). Outside
// the outline lies the neck, hair or background, and the edge between them
// is what a person annotating the chin looks at. Cootes and Taylor's AAMs
// sample a band outside the outline for the same reason.
//
// Each ring point is an affine combination of the landmarks: an outline point
// pushed away from the shape's centroid by `width` times its distance from it.
// So it follows any similarity of the shape, and the fitter's warp stays a
// function of the shape model's parameters alone. The appearance model used
// for synthesis and the landmarks the fitter returns are not affected.

#include <vector>

#include "platform/error.h"
#include "tracking/similarity_transform.h"

namespace th {

class FitBorder
{
public:
	// No ring: the fitter's mesh is the landmarks'.
	FitBorder() = default;

	// The ring around `mean` (2N): one point outside each vertex of the
	// mean's convex hull, `width` of that vertex's distance from the centroid
	// beyond it. InvalidArgument for a width outside (0, 1] or a degenerate mean.
	static Result<FitBorder> around(const ShapeVector &mean, double width);
	// A ring read back from a model file: the outline's point indices (each
	// below `numPoints`, no repeats, at least 3) and the width.
	static Result<FitBorder> fromParts(std::vector<int> outline, double width, int numPoints);

	bool empty() const { return outline_.empty(); }
	double width() const { return width_; }
	const std::vector<int> &outline() const { return outline_; }
	// Points of the fitter's mesh for a shape of `numPoints`: the landmarks, then
	// the ring.
	int meshPoints(int numPoints) const
	{
		return numPoints + static_cast<int>(outline_.size());
	}

	// `shape` (2N, N the points the ring was made for) and its ring into `out`
	// (resized to 2 * meshPoints(N) if it is not; no allocation once sized).
	// The combination is affine, so a displacement (a shape mode, a similarity
	// direction) extends by the same call.
	void extend(const ShapeVector &shape, ShapeVector &out) const;
	ShapeVector extended(const ShapeVector &shape) const;
	// Each column of `directions` (2N x k) extended.
	Eigen::MatrixXd extendedColumns(const Eigen::MatrixXd &directions) const;

private:
	std::vector<int> outline_;
	double width_ = 0;
	int numPoints_ = 0; // of the shapes it rings
};

} // namespace th
