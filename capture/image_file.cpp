#include "capture/image_file.h"

#include <cstring>

#include <opencv2/imgcodecs.hpp>

#include "capture/jpeg_header.h"

namespace th {

namespace {

uint32_t be32(const uint8_t *p)
{
	return uint32_t{ p[0] } << 24 | uint32_t{ p[1] } << 16 | uint32_t{ p[2] } << 8 | p[3];
}

} // namespace

Result<cv::Size> claimedImageSize(std::span<const uint8_t> bytes)
{
	// PNG: the signature, then the IHDR chunk (length, "IHDR", width, height).
	static constexpr uint8_t kPng[8] = { 0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n' };
	if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPng, 8) == 0) {
		if (bytes.size() < 24 || std::memcmp(bytes.data() + 12, "IHDR", 4) != 0)
			return Error{ ErrorCode::Corrupt, "a PNG file without its IHDR header" };
		const uint32_t w = be32(bytes.data() + 16), h = be32(bytes.data() + 20);
		if (w == 0 || h == 0 || w > 0x7fffffffu || h > 0x7fffffffu)
			return Error{ ErrorCode::Corrupt, "a PNG header claiming " +
				                                  std::to_string(w) + "x" +
				                                  std::to_string(h) };
		return cv::Size(static_cast<int>(w), static_cast<int>(h));
	}
	if (bytes.size() >= 2 && bytes[0] == 0xFF && bytes[1] == 0xD8) {
		Result<JpegSize> size = jpegFrameSize(bytes);
		if (!size)
			return size.error();
		return cv::Size(size->width, size->height);
	}
	return Error{ ErrorCode::NotFound, "neither PNG nor JPEG" };
}

Status readImageFile(const fs::path &path, cv::Mat &bgr)
{
	Result<std::string> bytes = readFile(path, kMaxImageFileBytes);
	if (!bytes)
		return bytes.error();
	const std::span<const uint8_t> view(reinterpret_cast<const uint8_t *>(bytes->data()),
	                                    bytes->size());
	Result<cv::Size> claimed = claimedImageSize(view);
	if (!claimed && claimed.error().code() != ErrorCode::NotFound)
		return claimed.error().withContext(path.string());
	if (claimed && static_cast<int64_t>(claimed->width) * claimed->height > kMaxImagePixels)
		return Error{ ErrorCode::Corrupt,
			      path.string() + ": the image claims " +
			              std::to_string(claimed->width) + "x" +
			              std::to_string(claimed->height) + " pixels, more than the " +
			              std::to_string(kMaxImagePixels) + " allowed" };
	try {
		const cv::Mat raw(1, static_cast<int>(bytes->size()), CV_8UC1, bytes->data());
		cv::imdecode(raw, cv::IMREAD_COLOR, &bgr);
	} catch (const cv::Exception &e) {
		return Error{ ErrorCode::Corrupt,
			      path.string() + ": cannot read image: " + e.what() };
	}
	if (bgr.empty())
		return Error{ ErrorCode::Corrupt,
			      path.string() + ": not an image OpenCV can read" };
	return {};
}

Result<cv::Mat> readImageFile(const fs::path &path)
{
	cv::Mat bgr;
	if (Status s = readImageFile(path, bgr); !s)
		return s.error();
	return bgr;
}

} // namespace th
