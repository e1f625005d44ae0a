#pragma once

// Frame-to-frame tracking (Section 4): each frame's fit starts from the previous
// one; the first frame, and any frame whose fit is judged lost, starts again from
// the face detector (or, for a head-mounted camera that finds no face, from where
// the face sat in the training frames).

#include <memory>

#include "tracking/aam_fitter.h"
#include "tracking/face_detector.h"
#include "tracking/landmark_predictor.h"

namespace th {

struct TrackerOptions {
	// From the previous frame: a frame-to-frame motion is within the finest level's
	// reach, so the coarse levels would only cost time.
	FitOptions track{ .maxIterations = 20, .tolerance = 0.02, .coarsestLevel = 0 };
	// From a detection or the prior: the whole pyramid, and more iterations.
	FitOptions init{ .maxIterations = 40, .tolerance = 0.02, .coarsestLevel = -1 };
	double minConfidence = 0.3; // below this the fit counts as lost
	// The maximum a posteriori fit on the model's prior shape model, chosen on
	// FGNET's development splits inside frames 0-499 (docs/tracking.md).
	FittingAlgorithmKind algorithm = FittingAlgorithmKind::MapProjectOut;
	double shapePrior = kShapePriorWeight; // map-project-out's prior weight
	// Restart a lost fit from dlib's landmark predictor too (in each detected
	// box, its points mapped to the model's markup), beside the detector's box
	// prior: when this is set, the tracker has a predictor and the model maps
	// its points. (trackSource loads the predictor, in about half a second.)
	bool predictorRestart = false;
};

struct TrackResult {
	ShapeVector shape;     // image pixels
	double confidence = 0; // 0 (lost) to 1
	double residual = 0;   // projected-out RMS residual, grey levels
	int iterations = 0;
	bool reinitialised = false; // the fit started from the detector or the prior
	bool detected = false;      // the detector found a face for the reinitialisation
};

class FaceTracker
{
public:
	// Borrows `model`; owns the detector (may be null: then the mean pose is
	// used); shares the landmark predictor (may be null; used only with a
	// detector and a model that maps its points).
	FaceTracker(const FaceModel &model, std::unique_ptr<FaceDetector> detector,
	            const TrackerOptions &options = {},
	            std::shared_ptr<const LandmarkPredictor> predictor = nullptr);
	~FaceTracker();

	const TrackResult &track(const cv::Mat &frame);
	void reset() { havePrevious_ = false; }
	// A predictor given after construction (the live process loads it on a
	// thread of its own, so that it does not delay the first frames).
	void setPredictor(std::shared_ptr<const LandmarkPredictor> predictor)
	{
		predictor_ = std::move(predictor);
	}

	// Residual and plausibility as one number in [0, 1]. (The tracker also demands
	// that the image holds about the model's contrast at the fit: see judge().)
	double confidence(const ShapeVector &shape, double residual) const;

private:
	void initialise(const cv::Mat &frame, FitResult &best, double &bestConfidence);
	// confidence() times a contrast check on the current frame at the fit.
	double judge(const FitResult &fit) const;

	const FaceModel &model_;
	AamFitter fitter_;
	std::unique_ptr<FaceDetector> detector_;
	std::shared_ptr<const LandmarkPredictor> predictor_;
	TrackerOptions options_;
	bool havePrevious_ = false;
	TrackResult result_;
	FitResult fit_, candidate_;
	double modelContrast_ = 0; // standard deviation of the finest level's mean appearance
};

} // namespace th
