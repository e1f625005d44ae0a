#pragma once

// Drives a fitting algorithm over the model's pyramid, coarse to fine: the grey
// image and its pyramid are built once per frame into buffers that are reused.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "platform/error.h"
#include "tracking/face_model.h"
#include "tracking/fitting_algorithm.h"
#include "tracking/map_project_out_ic.h"

namespace th {

struct FitOptions {
	int maxIterations = 20;  // per level
	double tolerance = 0.02; // stop when no landmark moves more (pixels of that level)
	int coarsestLevel = -1;  // -1: start at the model's coarsest level
};

struct FitResult {
	ShapeVector shape; // image pixels
	int iterations = 0;
	bool converged = false;
	double residual = 0; // at the finest level, grey levels RMS
	double contrast = 0; // at the finest level: see LevelFit
};

// The fitting algorithms by name: "map-project-out"
// (MapProjectOutInverseCompositional, on the model's prior shape model),
// "project-out" (ProjectOutInverseCompositional), "robust-project-out"
// (RobustProjectOutInverseCompositional) and "alternating"
// (AlternatingInverseCompositional).
enum class FittingAlgorithmKind { MapProjectOut, ProjectOut, RobustProjectOut, Alternating };

// The kind a name stands for; InvalidArgument (naming the choices) otherwise.
Result<FittingAlgorithmKind> fittingAlgorithmKind(const std::string &name);

// The shape model an algorithm of that kind fits `model` with: the prior shape
// model for map-project-out, the shape model for the others.
const ShapeModel &fittingShapeModel(const FaceModel &model, FittingAlgorithmKind kind);

class AamFitter
{
public:
	// An algorithm for one level of the model (which shape model it fits with
	// is the algorithm's choice).
	using AlgorithmFactory = std::function<std::unique_ptr<FittingAlgorithm>(const FaceModel &,
	                                                                         const FitLevel &)>;

	// Borrows `model`. Without a factory: project-out inverse compositional.
	explicit AamFitter(const FaceModel &model, const AlgorithmFactory &factory = {});
	// The algorithm of that kind on every level; `shapePrior` is the weight of
	// map-project-out's prior (MapProjectOutInverseCompositional).
	static AlgorithmFactory factoryFor(FittingAlgorithmKind kind,
	                                   double shapePrior = kShapePriorWeight);

	const FaceModel &model() const { return model_; }
	const FittingAlgorithm &algorithm(int level) const
	{
		return *algorithms_[static_cast<size_t>(level)];
	}
	int levels() const { return static_cast<int>(algorithms_.size()); }

	// The frame to fit (CV_8UC3 or CV_8UC1).
	void setImage(const cv::Mat &image);
	// That frame in grey (CV_32FC1) at pyramid `level`.
	const cv::Mat &levelImage(int level) const { return pyramid_[static_cast<size_t>(level)]; }
	// What the algorithms see of it: the grey image, or the model's features.
	const cv::Mat &levelFeatures(int level) const
	{
		return features_.empty() ? pyramid_[static_cast<size_t>(level)]
		                         : features_[static_cast<size_t>(level)];
	}

	void fit(const ShapeVector &initial, const FitOptions &options, FitResult &result);
	double residual(const ShapeVector &shape);

private:
	const FaceModel &model_;
	std::vector<std::unique_ptr<FittingAlgorithm>> algorithms_;
	std::vector<cv::Mat> pyramid_;
	// What the algorithms see when it is not grey levels: headers to the
	// extractors' buffers, one per level.
	std::vector<cv::Mat> features_;
	std::vector<FitFeatureExtractor> extractors_;
	cv::Mat grey8_;
	cv::Mat rowsDown_; // the pyramid's horizontal pass, reused
	ShapeVector levelShape_;
};

} // namespace th
