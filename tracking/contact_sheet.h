#pragma once

// Contact sheets: a grid of frames with their landmarks drawn, for a person to
// check by eye (fixture frames now; the frames proposed for labelling later).

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "platform/error.h"
#include "platform/file.h"
#include "platform/landmarks_csv.h"

namespace th {

struct SheetTile {
	cv::Mat image;          // BGR
	std::vector<double> xy; // landmarks x0,y0,... in image pixels (may be empty)
	std::string caption;
};

// Tiles in a grid of `columns`, each drawn at its own size, landmarks as small dots.
cv::Mat composeContactSheet(const std::vector<SheetTile> &tiles, int columns);

// `count` frames spread over the takes of a corpus and over each take's
// duration, captioned with the take id, frame and the phone being spoken.
Result<std::vector<SheetTile>> sampleCorpusTiles(const fs::path &corpusDir, int count);

// Every n-th of `marks`' rows (the frames of `uri`, in order, as `trackSource`
// wrote them) with its landmarks and confidence, `count` in all, for a person
// to check the tracking by eye. Errors are the source's.
Result<std::vector<SheetTile>> sampleTrackedTiles(const std::string &uri,
                                                  const LandmarkTable &marks, int count);

// PNG, written atomically.
Status writePng(const fs::path &path, const cv::Mat &image);

} // namespace th
