#pragma once

// Landmark sequences as CSV: a header row "frame,x0,y0,...,xN-1,yN-1" (with an
// optional trailing "confidence" column from a tracker), then one row per frame,
// in pixels with the origin at the top left. Any number of points and any
// markup scheme; iBUG 68-point order is the project's default.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"

namespace th {

// Landmark coordinates are pixels of an image: one beyond a million pixels
// from the origin is a corrupt file, refused by the readers (.pts too) before
// a triangulation or a warp sizes anything by it.
inline constexpr double kMaxLandmarkCoordinate = 1e6;

struct LandmarkTable {
	int numPoints = 0;
	std::vector<int64_t> frame;     // frame index per row, strictly increasing
	std::vector<double> xy;         // rows()*2*numPoints, row-major x0,y0,x1,y1,...
	std::vector<double> confidence; // empty, or one per row (tracker output)

	size_t rows() const { return frame.size(); }
	const double *row(size_t r) const
	{
		return xy.data() + r * 2 * static_cast<size_t>(numPoints);
	}
	double *row(size_t r) { return xy.data() + r * 2 * static_cast<size_t>(numPoints); }
};

// The header row is required and must name the columns exactly as written by
// writeLandmarksCsv; every row must have all columns and finite numbers.
Result<LandmarkTable> readLandmarksCsv(const fs::path &path);

// Atomic (temporary file + rename). Coordinates and confidences are written with
// four decimals, fixed, so the same data always gives a byte-identical file.
Status writeLandmarksCsv(const fs::path &path, const LandmarkTable &table);

} // namespace th
