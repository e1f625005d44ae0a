#pragma once

// The phoneme similarity matrix (Eqs. 1-2) as a picture, as Table 1 shows a
// part of it: every pair of phones a cell coloured by S (viridis, 0 to 1), the
// phones grouped by class so that the classes stand out as blocks, pairs with
// a phone the codebook has not seen in grey, and a colour bar.

#include <vector>

#include <opencv2/core.hpp>

#include "synth/similarity_matrix.h"
#include "synth/speech/phone_set.h"

namespace th {

// All 40 phones grouped by class (vowels, stops, fricatives, ...), in index
// order within a class.
std::vector<Phone> phonesByClass();

// The heat map (BGR, 906 x 842 pixels: 20 a cell).
cv::Mat similarityHeatMap(const SimilarityMatrix &s);

} // namespace th
