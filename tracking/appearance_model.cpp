#include "tracking/appearance_model.h"

#include <opencv2/imgproc.hpp>

#include "platform/log.h"
#include "tracking/pca.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(AppearanceModel)

void toGreyFloat(const cv::Mat &bgr, cv::Mat &grey)
{
	if (bgr.type() == CV_32FC1) {
		bgr.copyTo(grey);
		return;
	}
	cv::Mat g;
	if (bgr.channels() == 3)
		cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
	else
		g = bgr;
	g.convertTo(grey, CV_32F);
}

Result<AppearanceModel> AppearanceModel::train(const PiecewiseAffineWarp &warp,
                                               const std::vector<cv::Mat> &images,
                                               const std::vector<ShapeVector> &shapes, int channels,
                                               const AppearanceModelOptions &options)
{
	if (images.size() != shapes.size() || images.size() < 2)
		return Error{
			ErrorCode::InvalidArgument,
			"an appearance model needs at least two images, each with its shape"
		};
	if (channels != 1 && channels != 3)
		return Error{ ErrorCode::InvalidArgument, "appearance channels must be 1 or 3" };
	const Eigen::Index d = static_cast<Eigen::Index>(warp.numPixels()) * channels;
	Eigen::MatrixXd samples(d, static_cast<Eigen::Index>(images.size()));
	std::vector<float> buf(static_cast<size_t>(d));
	cv::Mat grey;
	for (size_t i = 0; i < images.size(); ++i) {
		if (images[i].type() != CV_8UC3)
			return Error{ ErrorCode::InvalidArgument, "training image " +
				                                          std::to_string(i) +
				                                          " is not 8-bit colour" };
		if (shapes[i].size() != 2 * warp.numPoints())
			return Error{ ErrorCode::InvalidArgument,
				      "training shape " + std::to_string(i) +
				              " has the wrong point count" };
		if (channels == 3) {
			warp.warpToReference(images[i], shapes[i], buf.data());
		} else {
			toGreyFloat(images[i], grey);
			warp.warpToReference(grey, shapes[i], buf.data());
		}
		samples.col(static_cast<Eigen::Index>(i)) =
		        Eigen::Map<Eigen::VectorXf>(buf.data(), d).cast<double>();
	}
	return trainFromSamples(samples, channels, options);
}

Result<AppearanceModel> AppearanceModel::trainFromSamples(const Eigen::MatrixXd &samples,
                                                          int channels,
                                                          const AppearanceModelOptions &options)
{
	PcaOptions po;
	po.varianceShare = options.varianceShare;
	po.maxComponents = options.maxComponents;
	Result<PcaBasis> pca = computePca(samples, po);
	if (!pca)
		return pca.error().withContext("appearance model");
	AppearanceModel m;
	m.channels_ = channels;
	m.mean_ = pca->mean.cast<float>();
	m.components_ = pca->components.cast<float>();
	m.variances_ = pca->variances.cast<float>();
	TH_LOG(AppearanceModel, Info)
	        << "trained on " << samples.cols() << " images of " << samples.rows()
	        << " values: " << m.numParams() << " modes for "
	        << 100 * pca->variances.sum() / pca->totalVariance << "% of the variance";
	return m;
}

Result<AppearanceModel> AppearanceModel::fromParts(Eigen::VectorXf mean, Eigen::MatrixXf components,
                                                   Eigen::VectorXf variances, int channels)
{
	if ((channels < 1 || channels > 3) || mean.size() < 1 || mean.size() % channels != 0 ||
	    components.rows() != mean.size() || components.cols() != variances.size())
		return Error{ ErrorCode::Corrupt,
			      "appearance model parts have inconsistent sizes" };
	if (!mean.allFinite() || !components.allFinite() || !variances.allFinite())
		return Error{ ErrorCode::Corrupt, "appearance model holds non-finite numbers" };
	AppearanceModel m;
	m.channels_ = channels;
	m.mean_ = std::move(mean);
	m.components_ = std::move(components);
	m.variances_ = std::move(variances);
	return m;
}

void AppearanceModel::project(const float *pixels, Eigen::VectorXd &ba) const
{
	Eigen::Map<const Eigen::VectorXf> a(pixels, mean_.size());
	// b_a = P_a^T (a - mean), with the difference and the product kept per
	// thread: written as one expression, Eigen would make both temporaries
	// anew, an allocation each frame (the live tracker encodes every frame).
	thread_local Eigen::VectorXf difference, product;
	difference.resize(mean_.size());
	product.resize(components_.cols());
	difference.noalias() = a - mean_;
	product.noalias() = components_.transpose() * difference;
	ba = product.cast<double>();
}

void AppearanceModel::instance(const Eigen::VectorXd &ba, float *pixels) const
{
	Eigen::Map<Eigen::VectorXf> a(pixels, mean_.size());
	// b_a in single precision kept per thread: cast inside the expression, it
	// would be a temporary made anew, an allocation each frame.
	thread_local Eigen::VectorXf b;
	b = ba.cast<float>();
	a.noalias() = mean_ + components_ * b;
}

} // namespace th
