#pragma once

// The 2D similarity transform of a shape, in the parameterisation of Matthews and
// Baker's AAMs: x' = [1+a, -b; b, 1+a] x + t. It is the pose part of a shape (scale,
// rotation, translation), kept apart from the shape parameters b_s so that the
// face-space trajectories (Section 4) carry articulation only, and pose can drive
// the avatar independently (Section 5.1).

#include <Eigen/Core>

namespace th {

// Shapes are 2N vectors, interleaved x0, y0, x1, y1, ...
using ShapeVector = Eigen::VectorXd;

struct SimilarityTransform {
	double a = 0;
	double b = 0;
	double tx = 0;
	double ty = 0;

	double scale() const;
	double angle() const; // radians

	ShapeVector apply(const ShapeVector &shape) const;
	void apply(const double *in, double *out, int points) const;
	SimilarityTransform inverse() const;
	// (this ∘ other)(x) = this(other(x))
	SimilarityTransform compose(const SimilarityTransform &other) const;

	static SimilarityTransform fromScaleAngle(double scale, double angle, double tx, double ty);
};

// Least-squares similarity that maps `from` onto `to` (both 2N, N >= 2).
SimilarityTransform alignSimilarity(const ShapeVector &from, const ShapeVector &to);

// The directions a similarity moves `shape` in, to first order (2N x 4): scale
// and rotation about its centroid, then the x and y translations. Not
// normalised.
Eigen::MatrixXd similarityDirections(const ShapeVector &shape);

// Centroid and root-mean-square distance from it.
Eigen::Vector2d shapeCentroid(const ShapeVector &shape);
double shapeRmsRadius(const ShapeVector &shape);

} // namespace th
