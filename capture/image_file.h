#pragma once

// Image files (a training image, a background, a folder of frames) read as
// BGR. The size a PNG or JPEG header claims is checked before anything is
// decoded; OpenCV's own failures become errors that name the file.

#include <cstdint>
#include <span>

#include <opencv2/core.hpp>

#include "platform/error.h"
#include "platform/file.h"

namespace th {

// Well above any camera or photograph this project reads (a 64-megapixel
// frame is 192 MB as BGR); a header that claims more is a corrupt file.
inline constexpr int64_t kMaxImagePixels = int64_t{ 64 } << 20;
inline constexpr uint64_t kMaxImageFileBytes = uint64_t{ 256 } << 20;

// The width and height a PNG or JPEG file's header claims; NotFound for other
// formats (their size is known only once OpenCV decodes them).
Result<cv::Size> claimedImageSize(std::span<const uint8_t> bytes);

// Decodes `path` into `bgr` (reusing its storage when the size matches).
Status readImageFile(const fs::path &path, cv::Mat &bgr);
Result<cv::Mat> readImageFile(const fs::path &path);

} // namespace th
