// Image files: the size a header claims is checked before decoding, and every
// fault names the file.

#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <sys/stat.h>

#include "capture/image_file.h"
#include "temp_dir.h"

namespace th {
namespace {

std::string encoded(const cv::Mat &image, const std::string &ext)
{
	std::vector<uint8_t> bytes;
	EXPECT_TRUE(cv::imencode(ext, image, bytes));
	return std::string(bytes.begin(), bytes.end());
}

// Sets the big-endian 16- or 32-bit field at `at`.
void putBigEndian(std::string &s, size_t at, uint32_t v, int bytes)
{
	for (int i = 0; i < bytes; ++i)
		s[at + static_cast<size_t>(i)] = static_cast<char>(v >> (8 * (bytes - 1 - i)));
}

TEST(ImageFile, ReadsPngAndJpeg)
{
	test::TempDir dir;
	const cv::Mat image(30, 40, CV_8UC3, cv::Scalar(10, 200, 30));
	for (const char *ext : { ".png", ".jpg", ".bmp" }) {
		const fs::path path = dir / (std::string("a") + ext);
		test::writeText(path, encoded(image, ext));
		Result<cv::Mat> back = readImageFile(path);
		ASSERT_TRUE(back) << back.error().message();
		EXPECT_EQ(back->size(), image.size()) << ext;
	}
}

TEST(ImageFile, AHeaderClaimingAHugeImageIsRefusedBeforeDecoding)
{
	test::TempDir dir;
	const cv::Mat image(30, 40, CV_8UC3, cv::Scalar::all(128));
	std::string png = encoded(image, ".png");
	putBigEndian(png, 16, 100000, 4); // IHDR width
	putBigEndian(png, 20, 100000, 4); // IHDR height
	test::writeText(dir / "huge.png", png);
	Result<cv::Mat> r = readImageFile(dir / "huge.png");
	ASSERT_FALSE(r);
	EXPECT_EQ(r.error().message(), (dir / "huge.png").string() +
	                                       ": the image claims 100000x100000 pixels, more "
	                                       "than the 67108864 allowed");

	std::string jpeg = encoded(image, ".jpg");
	const size_t sof = jpeg.find("\xff\xc0");
	ASSERT_NE(sof, std::string::npos);
	putBigEndian(jpeg, sof + 5, 60000, 2); // height
	putBigEndian(jpeg, sof + 7, 60000, 2); // width
	test::writeText(dir / "huge.jpg", jpeg);
	r = readImageFile(dir / "huge.jpg");
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("claims 60000x60000"), std::string::npos)
	        << r.error().message();

	// A PNG cut off inside its header, and one that claims zero width.
	test::writeText(dir / "cut.png", png.substr(0, 20));
	r = readImageFile(dir / "cut.png");
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("cut.png: a PNG file without its IHDR"),
	          std::string::npos)
	        << r.error().message();
	putBigEndian(png, 16, 0, 4);
	test::writeText(dir / "zero.png", png);
	r = readImageFile(dir / "zero.png");
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("zero.png: a PNG header claiming 0x100000"),
	          std::string::npos)
	        << r.error().message();
}

TEST(ImageFile, OtherFaultsNameTheFile)
{
	test::TempDir dir;
	test::writeText(dir / "text.png", "not an image at all");
	Result<cv::Mat> r = readImageFile(dir / "text.png");
	ASSERT_FALSE(r);
	EXPECT_EQ(r.error().message(),
	          (dir / "text.png").string() + ": not an image OpenCV can read");
	r = readImageFile(dir / "missing.png");
	ASSERT_FALSE(r);
	EXPECT_EQ(r.error().code(), ErrorCode::NotFound);
	// A FIFO with no writer: refused at once, never waited on.
	ASSERT_EQ(::mkfifo((dir / "fifo.png").c_str(), 0600), 0);
	r = readImageFile(dir / "fifo.png");
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("a FIFO"), std::string::npos) << r.error().message();
}

} // namespace
} // namespace th
