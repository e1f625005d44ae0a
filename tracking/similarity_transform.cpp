#include "tracking/similarity_transform.h"

#include <cmath>

namespace th {

double SimilarityTransform::scale() const
{
	return std::hypot(1 + a, b);
}

double SimilarityTransform::angle() const
{
	return std::atan2(b, 1 + a);
}

void SimilarityTransform::apply(const double *in, double *out, int points) const
{
	const double c = 1 + a;
	for (int i = 0; i < points; ++i) {
		const double x = in[2 * i], y = in[2 * i + 1];
		out[2 * i] = c * x - b * y + tx;
		out[2 * i + 1] = b * x + c * y + ty;
	}
}

ShapeVector SimilarityTransform::apply(const ShapeVector &shape) const
{
	ShapeVector out(shape.size());
	apply(shape.data(), out.data(), static_cast<int>(shape.size() / 2));
	return out;
}

SimilarityTransform SimilarityTransform::inverse() const
{
	// [c -b; b c]^-1 = [c b; -b c] / (c^2 + b^2)
	const double c = 1 + a, d = c * c + b * b;
	const double ic = c / d, ib = -b / d;
	SimilarityTransform s;
	s.a = ic - 1;
	s.b = ib;
	s.tx = -(ic * tx - ib * ty);
	s.ty = -(ib * tx + ic * ty);
	return s;
}

SimilarityTransform SimilarityTransform::compose(const SimilarityTransform &o) const
{
	const double c1 = 1 + a, c2 = 1 + o.a;
	SimilarityTransform s;
	s.a = c1 * c2 - b * o.b - 1;
	s.b = c1 * o.b + b * c2;
	s.tx = c1 * o.tx - b * o.ty + tx;
	s.ty = b * o.tx + c1 * o.ty + ty;
	return s;
}

SimilarityTransform SimilarityTransform::fromScaleAngle(double scale, double angle, double tx,
                                                        double ty)
{
	SimilarityTransform s;
	s.a = scale * std::cos(angle) - 1;
	s.b = scale * std::sin(angle);
	s.tx = tx;
	s.ty = ty;
	return s;
}

Eigen::MatrixXd similarityDirections(const ShapeVector &shape)
{
	const Eigen::Vector2d c = shapeCentroid(shape);
	const Eigen::Index n = shape.size() / 2;
	Eigen::MatrixXd d(shape.size(), 4);
	for (Eigen::Index v = 0; v < n; ++v) {
		const double x = shape[2 * v] - c.x(), y = shape[2 * v + 1] - c.y();
		d.row(2 * v) << x, -y, 1, 0;
		d.row(2 * v + 1) << y, x, 0, 1;
	}
	return d;
}

Eigen::Vector2d shapeCentroid(const ShapeVector &shape)
{
	const Eigen::Index n = shape.size() / 2;
	Eigen::Vector2d c(0, 0);
	for (Eigen::Index i = 0; i < n; ++i)
		c += Eigen::Vector2d(shape[2 * i], shape[2 * i + 1]);
	return c / static_cast<double>(n);
}

double shapeRmsRadius(const ShapeVector &shape)
{
	const Eigen::Index n = shape.size() / 2;
	const Eigen::Vector2d c = shapeCentroid(shape);
	double s = 0;
	for (Eigen::Index i = 0; i < n; ++i)
		s += (Eigen::Vector2d(shape[2 * i], shape[2 * i + 1]) - c).squaredNorm();
	return std::sqrt(s / static_cast<double>(n));
}

SimilarityTransform alignSimilarity(const ShapeVector &from, const ShapeVector &to)
{
	// Closed form (Horn / Umeyama without reflection) on centred coordinates.
	const Eigen::Index n = from.size() / 2;
	const Eigen::Vector2d cf = shapeCentroid(from), ct = shapeCentroid(to);
	double sxx = 0, sxy = 0, norm = 0;
	for (Eigen::Index i = 0; i < n; ++i) {
		const double fx = from[2 * i] - cf.x(), fy = from[2 * i + 1] - cf.y();
		const double tX = to[2 * i] - ct.x(), tY = to[2 * i + 1] - ct.y();
		sxx += fx * tX + fy * tY;
		sxy += fx * tY - fy * tX;
		norm += fx * fx + fy * fy;
	}
	SimilarityTransform s;
	if (norm <= 0)
		return s;
	const double c = sxx / norm, d = sxy / norm;
	s.a = c - 1;
	s.b = d;
	s.tx = ct.x() - (c * cf.x() - d * cf.y());
	s.ty = ct.y() - (d * cf.x() + c * cf.y());
	return s;
}

} // namespace th
