#include "render/face_texture.h"

#include <string>

#include <GLES3/gl3.h>
#include <opencv2/imgproc.hpp>

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(FaceTexture)

namespace {

std::string sizeText(cv::Size s)
{
	return std::to_string(s.width) + "x" + std::to_string(s.height);
}

} // namespace

Result<MaskPadding> MaskPadding::create(const cv::Mat &mask, int margin)
{
	if (mask.empty() || mask.type() != CV_8UC1)
		return Error(ErrorCode::InvalidArgument,
		             "face texture: the mask must be a non-empty CV_8UC1 image");
	if (margin < 0)
		return Error(ErrorCode::InvalidArgument,
		             "face texture: margin " + std::to_string(margin) + " is negative");
	const int inside = cv::countNonZero(mask);
	if (inside == 0)
		return Error(ErrorCode::InvalidArgument, "face texture: the " +
		                                                 sizeText(mask.size()) +
		                                                 " mask has no pixel inside");

	MaskPadding p;
	p.size_ = mask.size();
	p.margin_ = margin;
	if (margin == 0 || inside == static_cast<int>(mask.total()))
		return p;

	// distanceTransform measures, for every non-zero pixel, the distance to the
	// nearest zero pixel and labels it with that pixel: so the outside is the
	// non-zero part here, and each inside pixel is its own label.
	cv::Mat outside = mask == 0;
	cv::Mat distance, labels;
	cv::distanceTransform(outside, distance, labels, cv::DIST_L2, cv::DIST_MASK_5,
	                      cv::DIST_LABEL_PIXEL);
	// Label -> pixel, read off the inside pixels themselves rather than relying
	// on the order OpenCV numbers them in.
	std::vector<int32_t> labelPixel(static_cast<size_t>(inside) + 1, -1);
	for (int y = 0; y < mask.rows; ++y) {
		const uint8_t *m = mask.ptr<uint8_t>(y);
		const int32_t *l = labels.ptr<int32_t>(y);
		for (int x = 0; x < mask.cols; ++x)
			if (m[x] && l[x] >= 0 && static_cast<size_t>(l[x]) < labelPixel.size())
				labelPixel[static_cast<size_t>(l[x])] = y * mask.cols + x;
	}
	const auto limit = static_cast<float>(margin);
	for (int y = 0; y < mask.rows; ++y) {
		const uint8_t *m = mask.ptr<uint8_t>(y);
		const float *d = distance.ptr<float>(y);
		const int32_t *l = labels.ptr<int32_t>(y);
		for (int x = 0; x < mask.cols; ++x) {
			if (m[x] || d[x] > limit || l[x] < 0 ||
			    static_cast<size_t>(l[x]) >= labelPixel.size())
				continue;
			const int32_t from = labelPixel[static_cast<size_t>(l[x])];
			if (from < 0)
				continue;
			p.to_.push_back(y * mask.cols + x);
			p.from_.push_back(from);
		}
	}
	return p;
}

void MaskPadding::apply(const cv::Mat &bgr, cv::Mat &rgba) const
{
	// cvtColor reuses rgba when it already has the size and type; the gather
	// below needs its rows contiguous (a view into a larger image is not).
	if (!rgba.isContinuous())
		rgba.release();
	cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
	// Whole pixels as one 32-bit word (the Mat's data is aligned).
	auto *pixels = reinterpret_cast<uint32_t *>(rgba.data);
	for (size_t i = 0; i < to_.size(); ++i)
		pixels[to_[i]] = pixels[from_[i]];
}

Result<std::unique_ptr<FaceTexture>> FaceTexture::create(const cv::Mat &mask, int margin)
{
	auto padding = MaskPadding::create(mask, margin);
	if (!padding)
		return padding.error();
	GLint maxSize = 0;
	glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
	if (mask.cols > maxSize || mask.rows > maxSize)
		return Error(ErrorCode::Unsupported, "face texture: " + sizeText(mask.size()) +
		                                             " exceeds GL_MAX_TEXTURE_SIZE " +
		                                             std::to_string(maxSize));

	std::unique_ptr<FaceTexture> t(new FaceTexture);
	t->padding_ = std::move(*padding);
	t->staging_.create(mask.size(), CV_8UC4);
	t->staging_.setTo(cv::Scalar::all(0));

	glGetError(); // clear what came before
	t->texture_ = makeGlTexture();
	glBindTexture(GL_TEXTURE_2D, t->texture_.get());
	// Immutable storage, one level: the texture changes every frame, so no
	// mipmaps (building them per frame would cost more than the face gains).
	glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, mask.cols, mask.rows);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
	glBindTexture(GL_TEXTURE_2D, 0);
	if (const GLenum e = glGetError(); e != GL_NO_ERROR)
		return Error(ErrorCode::Device,
		             "face texture: making the " + sizeText(mask.size()) +
		                     " RGBA8 texture failed: GL error " + std::to_string(e));
	TH_LOG(FaceTexture, Debug) << sizeText(mask.size()) << " face texture, "
	                           << t->padding_.paddedPixels() << " pixels padded";
	return t;
}

FaceTexture::~FaceTexture() = default;

Status FaceTexture::update(const cv::Mat &bgr)
{
	if (bgr.type() != CV_8UC3 || bgr.size() != size())
		return Error(ErrorCode::InvalidArgument,
		             "face texture: the shape-normalised image must be CV_8UC3 " +
		                     sizeText(size()) + ", not type " + std::to_string(bgr.type()) +
		                     " " + sizeText(bgr.size()));
	padding_.apply(bgr, staging_);
	glBindTexture(GL_TEXTURE_2D, texture_.get());
	// RGBA rows are a multiple of 4 bytes, so the default unpack alignment (4)
	// is right; set it anyway, as something else may have changed it.
	glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
	glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
	glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, staging_.cols, staging_.rows, GL_RGBA,
	                GL_UNSIGNED_BYTE, staging_.data);
	glBindTexture(GL_TEXTURE_2D, 0);
	return {};
}

} // namespace th
