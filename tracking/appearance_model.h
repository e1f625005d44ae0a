#pragma once

// The appearance model of Section 3: PCA of the shape-normalised pixels,
// a ≈ ā + P_a b_a. It lives on a reference frame (a PiecewiseAffineWarp): the
// pixel vector is that frame's face pixels, channels interleaved (RGB for the
// paper's synthesis model, grey or two feature channels for the fitter's models,
// tracking/fit_features.h).

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "platform/error.h"
#include "tracking/piecewise_affine_warp.h"

namespace th {

struct AppearanceModelOptions {
	double varianceShare = 0.95;
	int maxComponents = 0;
};

class AppearanceModel
{
public:
	AppearanceModel() = default;

	// Warp every training image from its landmarks to the reference frame and
	// compute the PCA of the pixels. Images are CV_8UC3 (channels = 3 keeps
	// colour; channels = 1 converts to grey first).
	static Result<AppearanceModel> train(const PiecewiseAffineWarp &warp,
	                                     const std::vector<cv::Mat> &images,
	                                     const std::vector<ShapeVector> &shapes, int channels,
	                                     const AppearanceModelOptions &options = {});
	// Train from pixel vectors already in the reference frame (one per column).
	static Result<AppearanceModel> trainFromSamples(const Eigen::MatrixXd &samples,
	                                                int channels,
	                                                const AppearanceModelOptions &options = {});
	static Result<AppearanceModel> fromParts(Eigen::VectorXf mean, Eigen::MatrixXf components,
	                                         Eigen::VectorXf variances, int channels);

	int channels() const { return channels_; }
	int numParams() const { return static_cast<int>(components_.cols()); }
	Eigen::Index dims() const { return mean_.size(); }
	const Eigen::VectorXf &mean() const { return mean_; }
	const Eigen::MatrixXf &components() const { return components_; }
	const Eigen::VectorXf &variances() const { return variances_; }

	// b_a = P_a^T (a - ā)
	void project(const float *pixels, Eigen::VectorXd &ba) const;
	// a = ā + P_a b_a, into `pixels` (dims() floats)
	void instance(const Eigen::VectorXd &ba, float *pixels) const;

private:
	int channels_ = 0;
	Eigen::VectorXf mean_;
	Eigen::MatrixXf components_;
	Eigen::VectorXf variances_;
};

// Convert a BGR8 image to the grey float image the fitter works on.
void toGreyFloat(const cv::Mat &bgr, cv::Mat &grey);

} // namespace th
