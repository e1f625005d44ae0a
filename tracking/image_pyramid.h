#pragma once

// One level down the fitter's image pyramid: what cv::pyrDown computes (the
// 5-tap binomial kernel [1 4 6 4 1] / 16 at even pixels, borders reflected
// without repeating the edge pixel, the size halved rounding up), written out
// because cv::pyrDown allocates its working rows on every call and the tracker
// runs it on every frame. Equal to cv::pyrDown up to float rounding.

#include <opencv2/core.hpp>

namespace th {

// `src` CV_32FC1; `dst` and `rows` (the horizontal pass) are reused when their
// size is unchanged, so a frame of the same size allocates nothing.
void pyramidDown(const cv::Mat &src, cv::Mat &dst, cv::Mat &rows);

} // namespace th
