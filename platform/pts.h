#pragma once

// Single shapes as .pts files (the ISBE/iBUG convention):
//   version: 1
//   n_points: N
//   {
//   x y        (N lines)
//   }
// Coordinates are taken as written; conventions such as menpo's 1-based
// coordinates are the caller's business.

#include <span>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"

namespace th {

// Interleaved x0,y0,x1,y1,...; n_points must match the points present.
Result<std::vector<double>> readPts(const fs::path &path);

// Atomic; numbers in the shortest form that reads back exactly.
Status writePts(const fs::path &path, std::span<const double> xy);

} // namespace th
