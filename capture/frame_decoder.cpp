#include "capture/frame_decoder.h"

#include <opencv2/imgproc.hpp>
#include <turbojpeg.h>

namespace th {

namespace {

// Large enough for any camera and small enough that a forged header cannot
// make us allocate gigabytes.
constexpr int kMaxDimension = 16384;

bool plausibleSize(int width, int height)
{
	return width > 0 && height > 0 && width <= kMaxDimension && height <= kMaxDimension;
}

} // namespace

FrameDecoder::FrameDecoder() : tj_(tjInitDecompress())
{}

FrameDecoder::~FrameDecoder()
{
	if (tj_)
		tjDestroy(tj_);
}

Status FrameDecoder::decode(const CapturedFrame &frame, cv::Mat &bgr)
{
	const std::span<const uint8_t> data = frame.bytes();
	if (frame.pixelFormat == "MJPG")
		return decodeJpeg(data, bgr);
	if (frame.pixelFormat == "YUYV")
		return decodeYuyv(data, frame.width, frame.height, frame.bytesPerLine, bgr);
	if (frame.pixelFormat == "NV12")
		return decodeNv12(data, frame.width, frame.height, frame.bytesPerLine, bgr);
	return Error{ ErrorCode::Unsupported,
		      "no decoder for pixel format \"" + frame.pixelFormat + "\"" };
}

Status FrameDecoder::decodeJpeg(std::span<const uint8_t> jpeg, cv::Mat &bgr)
{
	if (!tj_)
		return Error{ ErrorCode::Internal, "TurboJPEG did not initialise" };
	if (jpeg.size() < 4 || jpeg.size() > (size_t{ 1 } << 30))
		return Error{ ErrorCode::Corrupt,
			      "JPEG frame of " + std::to_string(jpeg.size()) + " bytes" };
	int width = 0, height = 0, subsampling = 0, colourspace = 0;
	// TurboJPEG takes a non-const pointer but does not write through it.
	unsigned char *src = const_cast<unsigned char *>(jpeg.data());
	const unsigned long size = static_cast<unsigned long>(jpeg.size());
	if (tjDecompressHeader3(tj_, src, size, &width, &height, &subsampling, &colourspace) != 0)
		return Error{ ErrorCode::Corrupt,
			      std::string("JPEG header does not decode: ") + tjGetErrorStr2(tj_) };
	if (!plausibleSize(width, height))
		return Error{ ErrorCode::Corrupt, "JPEG frame claims " + std::to_string(width) +
			                                  "x" + std::to_string(height) };
	bgr.create(height, width, CV_8UC3);
	// TJFLAG_STOPONWARNING: a truncated or damaged frame is an error, not a
	// grey-filled image that would pass as a face.
	if (tjDecompress2(tj_, src, size, bgr.data, width, static_cast<int>(bgr.step[0]), height,
	                  TJPF_BGR, TJFLAG_STOPONWARNING) != 0)
		return Error{ ErrorCode::Corrupt,
			      std::string("JPEG frame does not decode: ") + tjGetErrorStr2(tj_) };
	return {};
}

Status FrameDecoder::decodeYuyv(std::span<const uint8_t> data, int width, int height,
                                int bytesPerLine, cv::Mat &bgr)
{
	if (!plausibleSize(width, height) || width % 2 != 0)
		return Error{ ErrorCode::Corrupt, "YUYV frame of " + std::to_string(width) + "x" +
			                                  std::to_string(height) };
	const size_t stride = bytesPerLine > 0 ? static_cast<size_t>(bytesPerLine)
	                                       : static_cast<size_t>(width) * 2;
	if (stride < static_cast<size_t>(width) * 2 ||
	    data.size() < stride * static_cast<size_t>(height))
		return Error{ ErrorCode::Corrupt, "YUYV frame of " + std::to_string(data.size()) +
			                                  " bytes is short for " +
			                                  std::to_string(width) + "x" +
			                                  std::to_string(height) };
	const cv::Mat src(height, width, CV_8UC2, const_cast<uint8_t *>(data.data()), stride);
	cv::cvtColor(src, bgr, cv::COLOR_YUV2BGR_YUYV);
	return {};
}

Status FrameDecoder::decodeNv12(std::span<const uint8_t> data, int width, int height,
                                int bytesPerLine, cv::Mat &bgr)
{
	if (!plausibleSize(width, height) || width % 2 != 0 || height % 2 != 0)
		return Error{ ErrorCode::Corrupt, "NV12 frame of " + std::to_string(width) + "x" +
			                                  std::to_string(height) };
	const size_t stride =
	        bytesPerLine > 0 ? static_cast<size_t>(bytesPerLine) : static_cast<size_t>(width);
	const size_t rows = static_cast<size_t>(height) * 3 / 2;
	if (stride < static_cast<size_t>(width) || data.size() < stride * rows)
		return Error{ ErrorCode::Corrupt, "NV12 frame of " + std::to_string(data.size()) +
			                                  " bytes is short for " +
			                                  std::to_string(width) + "x" +
			                                  std::to_string(height) };
	// Y plane then the interleaved CbCr plane at half height, same stride:
	// OpenCV reads them as one single-channel image 3/2 as tall.
	const cv::Mat src(static_cast<int>(rows), width, CV_8UC1,
	                  const_cast<uint8_t *>(data.data()), stride);
	cv::cvtColor(src, bgr, cv::COLOR_YUV2BGR_NV12);
	return {};
}

} // namespace th
