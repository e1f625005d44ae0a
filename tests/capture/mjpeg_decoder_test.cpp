#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "capture/mjpeg_decoder.h"
#include "synthetic_take.h"

namespace th {
namespace {

std::vector<uint8_t> encode(const cv::Mat &img, int quality = 95)
{
	std::vector<uint8_t> jpeg;
	EXPECT_TRUE(cv::imencode(".jpg", img, jpeg, { cv::IMWRITE_JPEG_QUALITY, quality }));
	return jpeg;
}

// Offset of the first marker `code` (0xFF code) after SOI.
size_t findMarker(const std::vector<uint8_t> &jpeg, uint8_t code)
{
	for (size_t i = 2; i + 1 < jpeg.size(); i++)
		if (jpeg[i] == 0xFF && jpeg[i + 1] == code)
			return i;
	return std::string::npos;
}

TEST(MjpegDecoder, DecodesIntoTheSameBuffer)
{
	auto d = MjpegDecoder::create();
	ASSERT_TRUE(d) << d.error().message();
	cv::Mat bgr;
	const cv::Mat a = test::syntheticImage(1);
	ASSERT_TRUE((*d)->decode(encode(a), bgr));
	ASSERT_EQ(bgr.type(), CV_8UC3);
	ASSERT_EQ(bgr.size(), a.size());
	// Close to the original (JPEG is lossy, and libavcodec is not libjpeg).
	EXPECT_LT(cv::norm(bgr, a, cv::NORM_L1) / static_cast<double>(a.total() * 3), 3.0);
	EXPECT_NEAR(test::squarePosition(bgr), test::squarePosition(a), 1);
	const uint8_t *storage = bgr.data;
	ASSERT_TRUE((*d)->decode(encode(test::syntheticImage(2)), bgr));
	EXPECT_EQ(bgr.data, storage);
	EXPECT_NEAR(test::squarePosition(bgr), test::squarePosition(test::syntheticImage(2)), 1);
}

TEST(MjpegDecoder, ColoursAreRight)
{
	auto d = MjpegDecoder::create();
	ASSERT_TRUE(d);
	const cv::Mat img(32, 32, CV_8UC3, cv::Scalar(200, 60, 20)); // B, G, R
	cv::Mat bgr;
	ASSERT_TRUE((*d)->decode(encode(img, 100), bgr));
	const cv::Vec3b px = bgr.at<cv::Vec3b>(16, 16);
	EXPECT_NEAR(px[0], 200, 4);
	EXPECT_NEAR(px[1], 60, 4);
	EXPECT_NEAR(px[2], 20, 4);
}

TEST(MjpegDecoder, CameraFramesWithoutHuffmanTables)
{
	// UVC cameras send MJPEG without DHT segments (the standard tables are implied).
	std::vector<uint8_t> jpeg = encode(test::syntheticImage(3));
	for (size_t at = findMarker(jpeg, 0xC4); at != std::string::npos;
	     at = findMarker(jpeg, 0xC4)) {
		const size_t len = size_t{ jpeg[at + 2] } << 8 | jpeg[at + 3];
		jpeg.erase(jpeg.begin() + static_cast<long>(at),
		           jpeg.begin() + static_cast<long>(at + 2 + len));
	}
	auto d = MjpegDecoder::create();
	ASSERT_TRUE(d);
	cv::Mat bgr;
	Status s = (*d)->decode(jpeg, bgr);
	ASSERT_TRUE(s) << s.error().message();
	EXPECT_NEAR(test::squarePosition(bgr), test::squarePosition(test::syntheticImage(3)), 1);
}

TEST(MjpegDecoder, DamagedFramesAreErrorsNotStaleImages)
{
	auto d = MjpegDecoder::create();
	ASSERT_TRUE(d);
	cv::Mat bgr;
	const std::vector<uint8_t> good = encode(test::syntheticImage(0));
	ASSERT_TRUE((*d)->decode(good, bgr));

	std::vector<uint8_t> badTable = good;
	const size_t dqt = findMarker(badTable, 0xDB);
	ASSERT_NE(dqt, std::string::npos);
	badTable[dqt + 2] = 0x7F; // quantisation table length far too long
	std::vector<uint8_t> cut(good.begin(), good.begin() + static_cast<long>(good.size() / 3));
	std::vector<uint8_t> junk = { 0xFF, 0xD8, 1, 2, 3, 4, 5, 6 };
	for (const std::vector<uint8_t> *bad : { &badTable, &cut, &junk }) {
		Status s = (*d)->decode(*bad, bgr);
		ASSERT_FALSE(s);
		EXPECT_EQ(s.error().code(), ErrorCode::Corrupt);
	}
	EXPECT_FALSE((*d)->decode({}, bgr));
	// And the decoder still works afterwards.
	ASSERT_TRUE((*d)->decode(good, bgr));
}

} // namespace
} // namespace th
