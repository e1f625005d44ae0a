#include "live/synthesis_composer.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace th {

namespace {

int evenUp(int v)
{
	return v + (v & 1);
}

} // namespace

cv::Size SynthesisComposer::size() const
{
	if (!avatar_)
		return background_.size();
	const cv::Size a = avatar_->size();
	if (!sideBySide_)
		return a;
	return { evenUp(a.width + scaledWidth()), a.height };
}

Status SynthesisComposer::compose(const Synthesis &s, size_t f, cv::Mat &out)
{
	if (!avatar_) {
		face_.frame(s, f, background_, out);
		return {};
	}
	face_.shapeNormalisedImage(s, f, texture_);
	bs_ = s.params.row(static_cast<Eigen::Index>(f)).head(s.shapeParams).transpose();
	const glm::mat4 pose = avatar_->sweepPose(static_cast<double>(f) / fps_);
	if (!sideBySide_)
		return avatar_->render(bs_, texture_, pose, out);
	if (Status r = avatar_->render(bs_, texture_, pose, avatarFrame_); !r)
		return r;
	face_.frame(s, f, background_, flat_);
	out.create(size(), CV_8UC3);
	out.setTo(cv::Scalar::all(0));
	const cv::Size a = avatar_->size();
	cv::resize(flat_, flatScaled_, cv::Size(scaledWidth(), a.height), 0, 0, cv::INTER_AREA);
	flatScaled_.copyTo(out(cv::Rect(0, 0, flatScaled_.cols, a.height)));
	avatarFrame_.copyTo(out(cv::Rect(flatScaled_.cols, 0, a.width, a.height)));
	return {};
}

int SynthesisComposer::scaledWidth() const
{
	return static_cast<int>(std::lround(static_cast<double>(background_.cols) *
	                                    avatar_->size().height / background_.rows));
}

} // namespace th
