#pragma once

// Choosing the ~30 frames to label (Section 3: "30 images are selected for hand
// labelling covering a broad range of the mouth shapes"): greedy farthest-point
// (k-centre) selection in a low-dimensional description of each frame, so that the
// set spans the variation instead of sampling its most common states.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace th {

// A compact appearance descriptor of a frame: the grey image, blurred and reduced
// to `width` x `height`, zero-mean and unit-norm (lighting-insensitive).
Eigen::VectorXf frameDescriptor(const cv::Mat &bgr, int width = 32, int height = 24);

// `features`: one row per frame. Projects onto the leading principal components,
// then picks `count` rows by farthest-point sampling, starting from the frame
// nearest the mean. Returns row indices in ascending order.
std::vector<int> selectCoveringFrames(const Eigen::MatrixXf &features, int count,
                                      int components = 10);

} // namespace th
