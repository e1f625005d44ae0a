#include "tracking/face_tracker.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(FaceTracker)

FaceTracker::FaceTracker(const FaceModel &model, std::unique_ptr<FaceDetector> detector,
                         const TrackerOptions &options,
                         std::shared_ptr<const LandmarkPredictor> predictor)
        : model_(model),
          fitter_(model, AamFitter::factoryFor(options.algorithm, options.shapePrior)),
          detector_(std::move(detector)), predictor_(std::move(predictor)), options_(options)
{
	const Eigen::VectorXf &a0 = model_.fitLevels().front().grey.mean();
	modelContrast_ = std::sqrt(static_cast<double>((a0.array() - a0.mean()).square().mean()));
}

FaceTracker::~FaceTracker() = default;

double FaceTracker::judge(const FitResult &fit) const
{
	double c = confidence(fit.shape, fit.residual);
	if (c <= 0)
		return c;
	// The projected-out residual ignores gain and bias, so a blank or washed-out
	// frame (a covered lens, a dropped frame) fits "perfectly" wherever the shape
	// is. A face must show at least part of the model's contrast: full confidence
	// from half of it, none below 15%.
	const double ratio = fit.contrast / std::max(1e-6, modelContrast_);
	return c * std::clamp((ratio - 0.15) / (0.5 - 0.15), 0.0, 1.0);
}

double FaceTracker::confidence(const ShapeVector &shape, double residual) const
{
	// The residual relative to what the model leaves on frames it was not trained on
	// (measured by leave-one-out at training): ~1 for a good fit.
	const double ref = std::max(1e-3, model_.fitLevels().front().residualScale);
	const double excess = std::max(0.0, residual / ref - 1.0);
	double c = std::exp(-0.5 * excess * excess);

	// A fit that collapsed, exploded or turned over is lost whatever its residual.
	// The similarity that best maps the mean shape onto the fit is close enough to
	// the model's pose for these wide bounds, and costs no allocation.
	if (!shape.allFinite())
		return 0;
	const SimilarityTransform pose = alignSimilarity(model_.shape().mean(), shape);
	const double scale = pose.scale() / model_.meanScale();
	double turn = pose.angle() - model_.meanPose().angle();
	turn = std::remainder(turn, 2 * std::numbers::pi);
	if (!(scale > 0.5 && scale < 2.0) || std::abs(turn) > 0.6)
		c = 0;
	return c;
}

void FaceTracker::initialise(const cv::Mat &frame, FitResult &best, double &bestConfidence)
{
	result_.reinitialised = true;
	result_.detected = false;
	std::vector<ShapeVector> starts;
	if (detector_ && model_.boxPrior()) {
		const bool predict =
		        options_.predictorRestart && predictor_ && model_.predictorMapping() &&
		        model_.predictorMapping()->sourcePoints() == predictor_->numPoints();
		int boxes = 0;
		for (const FaceBox &box : detector_->detect(frame)) {
			if (predict) {
				ShapeVector s = model_.predictorMapping()->apply(
				        predictor_->predict(frame, box));
				if (s.size() == 2 * model_.shape().numPoints())
					starts.push_back(std::move(s));
			}
			starts.push_back(shapeFromBox(model_, *model_.boxPrior(), box));
			if (++boxes == 2)
				break;
		}
		result_.detected = !starts.empty();
	}
	// Head-mounted: the face is where it was in training.
	starts.push_back(model_.meanPose().apply(model_.shape().mean()));
	for (const ShapeVector &s : starts) {
		fitter_.fit(s, options_.init, candidate_);
		const double c = judge(candidate_);
		if (c > bestConfidence) {
			bestConfidence = c;
			best = candidate_;
		}
	}
}

const TrackResult &FaceTracker::track(const cv::Mat &frame)
{
	fitter_.setImage(frame);
	double conf = -1;
	result_.reinitialised = false;
	result_.detected = false;
	if (havePrevious_) {
		fitter_.fit(result_.shape, options_.track, fit_);
		conf = judge(fit_);
	}
	if (conf < options_.minConfidence) {
		TH_LOG(FaceTracker, Debug) << "reinitialising (confidence " << conf << ")";
		initialise(frame, fit_, conf);
	}
	result_.shape = fit_.shape;
	result_.residual = fit_.residual;
	result_.iterations = fit_.iterations;
	result_.confidence = std::max(0.0, conf);
	havePrevious_ = result_.confidence >= options_.minConfidence;
	return result_;
}

} // namespace th
