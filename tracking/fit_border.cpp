#include "tracking/fit_border.h"

#include <algorithm>
#include <cassert>

#include <opencv2/imgproc.hpp>

namespace th {

Result<FitBorder> FitBorder::around(const ShapeVector &mean, double width)
{
	const int n = static_cast<int>(mean.size() / 2);
	if (!(width > 0 && width <= 1))
		return Error{ ErrorCode::InvalidArgument,
			      "the fit border's width must be in (0, 1]" };
	if (n < 3)
		return Error{ ErrorCode::InvalidArgument, "no outline around fewer than 3 points" };
	if (!mean.allFinite())
		return Error{ ErrorCode::InvalidArgument,
			      "no outline around a shape that is not finite" };
	std::vector<cv::Point2f> points;
	for (int i = 0; i < n; ++i)
		points.emplace_back(static_cast<float>(mean[2 * i]),
		                    static_cast<float>(mean[2 * i + 1]));
	std::vector<int> hull;
	cv::convexHull(points, hull, /*clockwise=*/false, /*returnPoints=*/false);
	return fromParts(std::move(hull), width, n);
}

Result<FitBorder> FitBorder::fromParts(std::vector<int> outline, double width, int numPoints)
{
	if (!(width > 0 && width <= 1))
		return Error{ ErrorCode::InvalidArgument,
			      "the fit border's width must be in (0, 1]" };
	if (outline.size() < 3)
		return Error{ ErrorCode::InvalidArgument,
			      "the fit border needs an outline of 3 points or more" };
	std::vector<int> sorted = outline;
	std::sort(sorted.begin(), sorted.end());
	if (sorted.front() < 0 || sorted.back() >= numPoints ||
	    std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
		return Error{ ErrorCode::InvalidArgument,
			      "the fit border's outline must name distinct points of the shape" };
	FitBorder b;
	b.outline_ = std::move(outline);
	b.width_ = width;
	b.numPoints_ = numPoints;
	return b;
}

void FitBorder::extend(const ShapeVector &shape, ShapeVector &out) const
{
	const Eigen::Index n = shape.size() / 2;
	// The outline indexes the shapes it was made for.
	assert(outline_.empty() || n == numPoints_);
	const Eigen::Index total = 2 * (n + static_cast<Eigen::Index>(outline_.size()));
	if (out.size() != total)
		out.resize(total);
	out.head(2 * n) = shape;
	if (outline_.empty())
		return;
	const Eigen::Vector2d c = shapeCentroid(shape);
	for (size_t j = 0; j < outline_.size(); ++j) {
		const Eigen::Index v = outline_[j];
		const Eigen::Index r = 2 * (n + static_cast<Eigen::Index>(j));
		out[r] = shape[2 * v] + width_ * (shape[2 * v] - c.x());
		out[r + 1] = shape[2 * v + 1] + width_ * (shape[2 * v + 1] - c.y());
	}
}

ShapeVector FitBorder::extended(const ShapeVector &shape) const
{
	ShapeVector out;
	extend(shape, out);
	return out;
}

Eigen::MatrixXd FitBorder::extendedColumns(const Eigen::MatrixXd &directions) const
{
	const Eigen::Index n = directions.rows() / 2;
	Eigen::MatrixXd out(2 * meshPoints(static_cast<int>(n)), directions.cols());
	ShapeVector column;
	for (Eigen::Index k = 0; k < directions.cols(); ++k) {
		extend(directions.col(k), column);
		out.col(k) = column;
	}
	return out;
}

} // namespace th
