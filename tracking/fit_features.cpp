#include "tracking/fit_features.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace th {

const char *FitFeatures::name() const
{
	return kind == FitFeatureKind::Grey ? "grey" : "igo";
}

Result<FitFeatureKind> fitFeatureKind(const std::string &name)
{
	if (name == "grey")
		return FitFeatureKind::Grey;
	if (name == "igo")
		return FitFeatureKind::GradientOrientations;
	return Error{ ErrorCode::InvalidArgument,
		      "unknown fitting features \"" + name + "\" (grey or igo)" };
}

const cv::Mat &FitFeatureExtractor::compute(const FitFeatures &features, const cv::Mat &grey)
{
	CV_Assert(grey.type() == CV_32FC1);
	if (features.kind == FitFeatureKind::Grey)
		return grey;
	// Grey levels per pixel: the 3x3 Sobel kernel sums 8 differences.
	cv::Sobel(grey, gx_, CV_32F, 1, 0, 3, 0.125, 0, cv::BORDER_REPLICATE);
	cv::Sobel(grey, gy_, CV_32F, 0, 1, 3, 0.125, 0, cv::BORDER_REPLICATE);
	out_.create(grey.size(), CV_32FC2);
	const float e2 = features.epsilon * features.epsilon;
	for (int y = 0; y < grey.rows; ++y) {
		const float *px = gx_.ptr<float>(y), *py = gy_.ptr<float>(y);
		float *o = out_.ptr<float>(y);
		for (int x = 0; x < grey.cols; ++x) {
			const float k = 1.0f / std::sqrt(px[x] * px[x] + py[x] * py[x] + e2);
			o[2 * x] = px[x] * k;
			o[2 * x + 1] = py[x] * k;
		}
	}
	return out_;
}

} // namespace th
