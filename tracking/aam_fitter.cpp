#include "tracking/aam_fitter.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "tracking/alternating_ic.h"
#include "tracking/image_pyramid.h"
#include "tracking/project_out_ic.h"
#include "tracking/robust_project_out_ic.h"

namespace th {

Result<FittingAlgorithmKind> fittingAlgorithmKind(const std::string &name)
{
	if (name == "map-project-out")
		return FittingAlgorithmKind::MapProjectOut;
	if (name == "project-out")
		return FittingAlgorithmKind::ProjectOut;
	if (name == "robust-project-out")
		return FittingAlgorithmKind::RobustProjectOut;
	if (name == "alternating")
		return FittingAlgorithmKind::Alternating;
	return Error{ ErrorCode::InvalidArgument,
		      "no fitting algorithm \"" + name +
		              "\" (there are map-project-out, project-out, robust-project-out and "
		              "alternating)" };
}

const ShapeModel &fittingShapeModel(const FaceModel &model, FittingAlgorithmKind kind)
{
	return kind == FittingAlgorithmKind::MapProjectOut ? model.priorShape() : model.shape();
}

AamFitter::AlgorithmFactory AamFitter::factoryFor(FittingAlgorithmKind kind, double shapePrior)
{
	if (kind == FittingAlgorithmKind::MapProjectOut)
		return [shapePrior](const FaceModel &model, const FitLevel &level) {
			return std::unique_ptr<FittingAlgorithm>(
			        new MapProjectOutInverseCompositional(
			                fittingShapeModel(model,
			                                  FittingAlgorithmKind::MapProjectOut),
			                level, shapePrior));
		};
	if (kind == FittingAlgorithmKind::RobustProjectOut)
		return [](const FaceModel &model, const FitLevel &level) {
			return std::unique_ptr<FittingAlgorithm>(
			        new RobustProjectOutInverseCompositional(model.shape(), level));
		};
	if (kind == FittingAlgorithmKind::Alternating)
		return [](const FaceModel &model, const FitLevel &level) {
			return std::unique_ptr<FittingAlgorithm>(
			        new AlternatingInverseCompositional(model.shape(), level));
		};
	return {};
}

AamFitter::AamFitter(const FaceModel &model, const AlgorithmFactory &factory) : model_(model)
{
	for (const FitLevel &level : model.fitLevels()) {
		if (factory)
			algorithms_.push_back(factory(model, level));
		else
			algorithms_.push_back(std::make_unique<ProjectOutInverseCompositional>(
			        model.shape(), level));
	}
	pyramid_.resize(model.fitLevels().size());
	levelShape_.resize(2 * model.shape().numPoints());
}

void AamFitter::setImage(const cv::Mat &image)
{
	if (image.channels() == 3) {
		cv::cvtColor(image, grey8_, cv::COLOR_BGR2GRAY);
		grey8_.convertTo(pyramid_[0], CV_32F);
	} else {
		// Straight from the caller's frame: keeping a header to it in grey8_ would
		// let the next colour frame's cvtColor write into the caller's buffer.
		image.convertTo(pyramid_[0], CV_32F);
	}
	for (size_t l = 1; l < pyramid_.size(); ++l)
		pyramidDown(pyramid_[l - 1], pyramid_[l], rowsDown_);
	const FitFeatures &f = model_.fitFeatures();
	if (f.kind != FitFeatureKind::Grey) {
		features_.resize(pyramid_.size());
		extractors_.resize(pyramid_.size());
		for (size_t l = 0; l < pyramid_.size(); ++l)
			features_[l] = extractors_[l].compute(f, pyramid_[l]);
	}
}

void AamFitter::fit(const ShapeVector &initial, const FitOptions &options, FitResult &result)
{
	const int coarsest = options.coarsestLevel < 0
	                             ? levels() - 1
	                             : std::min(options.coarsestLevel, levels() - 1);
	result.iterations = 0;
	result.converged = false;
	result.shape = initial;
	for (int l = coarsest; l >= 0; --l) {
		// pyrDown halves coordinates exactly (its kernel is centred on even pixels).
		const double k = std::ldexp(1.0, -l);
		levelShape_ = result.shape * k;
		LevelFit f = algorithms_[static_cast<size_t>(l)]->fit(
		        levelFeatures(l), levelShape_, options.maxIterations, options.tolerance);
		result.shape = levelShape_ / k;
		result.iterations += f.iterations;
		if (l == 0) {
			result.converged = f.converged;
			result.residual = f.residual;
			result.contrast = f.contrast;
		}
	}
}

double AamFitter::residual(const ShapeVector &shape)
{
	return algorithms_[0]->residual(levelFeatures(0), shape);
}

} // namespace th
