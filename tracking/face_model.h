#pragma once

// The person-specific face model of Section 3: independent shape and appearance
// models (no combined model: Section 3, [16]) on a shared reference frame, plus the
// grey-level models of the fitter's pyramid levels and the relation from a face
// detector's box to the model's pose. One versioned, checksummed file holds it all.

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "platform/array_file.h"
#include "platform/error.h"
#include "platform/file.h"
#include "tracking/appearance_model.h"
#include "tracking/fit_border.h"
#include "tracking/fit_features.h"
#include "tracking/markup_mapping.h"
#include "tracking/piecewise_affine_warp.h"
#include "tracking/shape_model.h"

namespace th {

struct FaceModelOptions {
	// The shape model is the tracker's too, so it keeps more than the
	// paper's typical 95%. On the 200-take fixture corpus (seed 7), 95% of
	// the 30 training frames' variance is 4 modes, and the tracker, short of
	// a mouth mode, re-initialised 467 times (200 of them each take's first
	// frame), with 164 frames below its confidence threshold and 0.24 px
	// mean landmark error. 98% keeps 5 modes: 200 re-initialisations, the
	// first frames only, none below the threshold, 0.06 px. 99% was chosen on
	// FGNET's development splits inside frames 0-499 (docs/tracking.md):
	// better than 98% on all three. The fitters let each shape parameter go
	// to ±5 standard deviations instead of the paper's ±3: 30 frames see a
	// rare movement too seldom to size its mode. 5 was chosen on the same
	// splits, the best mean of ±3 to ±8 and none, and better than ±3 on all
	// three.
	ShapeModelOptions shape{ .varianceShare = 0.99, .limitSds = 5.0 };
	// The shape model of the maximum a posteriori fitter (map-project-out,
	// tracking/map_project_out_ic.h), whose Gaussian prior lets it keep modes a
	// box would have to drop: 99.9% of the variance, the learned modes without
	// a box of their own. 99.9% was chosen on FGNET's development splits inside
	// frames 0-499 (docs/tracking.md), tied with all modes there; on the
	// fixture's development corpus (seed 8) all modes let a blink's eyelid go
	// 2.2 px off, 99.9% 1.4. None: that fitter uses `shape`.
	std::optional<ShapeModelOptions> priorShape =
	        ShapeModelOptions{ .varianceShare = 0.999, .limitSds = kMaxShapeLimitSds };
	// Add the closing of the eyes to the shape modes when the markup has iBUG
	// 68 eyes (tracking/eye_closure.h): the training frames may show no blink.
	bool eyeClosureMode = true;
	AppearanceModelOptions appearance; // the RGB model used for encoding and synthesis
	// Size of the synthesis reference frame relative to the mean training face:
	// 1 samples the face at the resolution it was captured at.
	double appearanceScale = 1.0;
	// The fitter's pyramid: level l works on the image downsampled by 2^l.
	int fitLevels = 2;
	// The fitter's grey models, whose modes project-out fitting projects out
	// of the error image: 99% of the grey-level variance, more than the RGB
	// model's 95%, so that less of how a face the training frames did not show
	// looks pulls the shape. 99% was chosen with map-project-out on FGNET's
	// development splits inside frames 0-499 (docs/tracking.md): better than
	// 95% on two of the three, tied on the third, and tied with 99.5%.
	AppearanceModelOptions fitAppearance{ .varianceShare = 0.99 };
	FitFeatures fitFeatures; // what the fitter's models see
	// The ring around the fitter's mesh (tracking/fit_border.h), as a share of
	// each outline point's distance from the centroid; 0 for none. 0.15 was
	// chosen on FGNET's development splits inside frames 0-499
	// (docs/tracking.md): the best of none and 0.05 to 0.2 on two of them,
	// tied on the third.
	double fitBorder = 0.15;
	std::string pointScheme = "ibug68"; // informational: the landmark markup
};

// One level of the fitter's pyramid: a reference frame at that level's scale and
// the appearance model of the fitter's features on it (`grey`: grey levels by
// default, FaceModel::fitFeatures()).
struct FitLevel {
	double scale = 1; // reference pixels per model unit (mean face scale / 2^level)
	// The ring of points the fitter's mesh adds outside the landmarks (the same
	// on every level; empty for none). `warp`'s mesh is the landmarks, then it.
	FitBorder border;
	PiecewiseAffineWarp warp;
	AppearanceModel grey;
	// RMS residual (grey levels) the model leaves on a face it was not trained on,
	// at that face's true shape: measured by leave-one-out over the training frames.
	// The tracker judges its fits against it.
	double residualScale = 0;
};

// Where a face detector's box puts the face: pose scale = scale * box width, and the
// centroid at the box centre plus (dx, dy) * box width. Learned on the training frames.
struct BoxPrior {
	double scale = 0;
	double dx = 0;
	double dy = 0;
	double rotation = 0; // mean in-plane angle of the training shapes
	int samples = 0;     // training frames it was learned from
};

// A face in face-space (Section 4): pose, b_s and b_a.
struct FaceEncoding {
	SimilarityTransform pose;
	Eigen::VectorXd bs;
	Eigen::VectorXd ba;
};

class FaceModel
{
public:
	FaceModel() = default;

	// Trains from colour images and their landmarks (image pixels).
	static Result<FaceModel> train(const std::vector<cv::Mat> &images,
	                               const std::vector<ShapeVector> &shapes,
	                               const FaceModelOptions &options = {});

	static Result<FaceModel> load(const fs::path &path);
	Status save(const fs::path &path) const;

	const ShapeModel &shape() const { return shape_; }
	// The maximum a posteriori fitter's shape model (FaceModelOptions::priorShape),
	// or shape() for a model trained without one. Same points and mean.
	const ShapeModel &priorShape() const { return priorShape_ ? *priorShape_ : shape_; }
	bool hasPriorShape() const { return priorShape_.has_value(); }
	const PiecewiseAffineWarp &warp() const { return warp_; }
	const AppearanceModel &appearance() const { return appearance_; }
	const std::vector<FitLevel> &fitLevels() const { return levels_; }
	// What the fitter's level models were trained on, and what it must compute.
	const FitFeatures &fitFeatures() const { return fitFeatures_; }
	const std::string &pointScheme() const { return pointScheme_; }
	// Mean pose scale of the training shapes: pixels per model unit.
	double meanScale() const { return meanScale_; }
	// Mean pose of the training shapes (for initialisation without a detector).
	const SimilarityTransform &meanPose() const { return meanPose_; }

	const std::optional<BoxPrior> &boxPrior() const { return boxPrior_; }
	void setBoxPrior(const BoxPrior &prior) { boxPrior_ = prior; }
	// dlib's 68 predicted points to this model's markup, learned on the
	// training frames; absent when the predictor was not available or found
	// too few of them.
	const std::optional<MarkupMapping> &predictorMapping() const { return predictorMapping_; }
	void setPredictorMapping(MarkupMapping mapping) { predictorMapping_ = std::move(mapping); }

	// A checksum of the model's contents: codebooks and trajectories name the model
	// they were made with.
	uint32_t fingerprint() const { return fingerprint_; }

	// Section 4: landmarks -> pose and b_s; warp to the mean shape -> b_a.
	// `scratch` is reused between calls.
	FaceEncoding encode(const cv::Mat &bgr, const ShapeVector &landmarks,
	                    std::vector<float> &scratch) const;
	// The same into `out`, whose vectors are reused: no allocation once sized.
	void encode(const cv::Mat &bgr, const ShapeVector &landmarks, FaceEncoding &out,
	            std::vector<float> &scratch) const;
	// (b_s, b_a) -> landmarks under `pose`, and the shape-normalised RGB image
	// (reference frame, CV_8UC3).
	ShapeVector landmarks(const FaceEncoding &e) const;
	void shapeNormalisedImage(const Eigen::VectorXd &ba, cv::Mat &image,
	                          std::vector<float> &scratch) const;

private:
	Status finish();
	ArrayFileWriter writer(bool full) const;

	ShapeModel shape_;
	std::optional<ShapeModel> priorShape_;
	PiecewiseAffineWarp warp_;
	AppearanceModel appearance_;
	std::vector<FitLevel> levels_;
	FitFeatures fitFeatures_;
	std::optional<BoxPrior> boxPrior_;
	std::optional<MarkupMapping> predictorMapping_;
	std::string pointScheme_;
	double meanScale_ = 1;
	SimilarityTransform meanPose_;
	double appearanceScale_ = 1;
	uint32_t fingerprint_ = 0;
};

} // namespace th
