#pragma once

// The tracker measured against ground truth (`talkinghead eval track`): on an
// annotated video (train on annotated frames chosen as `label` chooses them,
// track the whole video from frame 0, score the annotated frames not trained
// on, in inter-ocular distances) or on a corpus with exact landmarks (train on
// frames of all but the last takes, score the held-out takes in pixels).

#include <array>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"
#include "tracking/annotated_frames.h"
#include "tracking/corpus_tracking.h"
#include "tracking/face_model.h"

namespace th {

// Per-frame errors and their summary.
struct ErrorStats {
	std::vector<double> errors;

	double mean() const;
	double quantile(double q) const; // the q-th of the sorted errors (q in [0, 1])
	double max() const;
	double shareAbove(double threshold) const;
};

// How well the tracker's confidence predicts its error: what a live user needs
// to know when the avatar cannot be trusted.
struct ConfidenceCalibration {
	double threshold = 0; // frames at or above it are accepted
	double pearson = 0;   // r of confidence with error (negative is good)
	double spearman = 0;  // the same on ranks
	size_t accepted = 0, rejected = 0;
	double acceptedMean = 0, acceptedMax = 0; // error of the accepted frames
	double rejectedMean = 0;                  // NaN without rejected frames
};

// `errors` and `confidence` frame by frame (the same length); NaN figures
// where there are too few frames.
ConfidenceCalibration calibrateConfidence(const std::vector<double> &errors,
                                          const std::vector<double> &confidence, double threshold);

// The mean distance between corresponding points of two shapes of `points` points.
double meanPointError(const double *a, const double *b, int points);

// How much of an error, frame by frame, is one constant offset per point.
// A fitter (or a shape model) that places a point a fixed way off the
// annotation on every frame scored, as when the annotator placed it otherwise
// on those frames than on the training frames, shows a large offset; errors
// that come and go show a small one.
struct ConstantOffset {
	// The mean over points of the length of each point's mean offset.
	double mean = 0;
	// The mean error left, frame by frame, once each point's mean offset over
	// the frames is taken away (an oracle: it uses the annotations of the
	// frames scored).
	double errorWithout = 0;
};

// `offsets`: per frame, each point's (x, y) offset from the truth (2N, any
// unit, e.g. inter-ocular distances). Zeros for no frames.
ConstantOffset constantOffset(const std::vector<ShapeVector> &offsets);

struct VideoEvaluationOptions {
	int trainCount = 30;
	// The frames to train on; empty: trainCount annotated frames chosen to cover
	// the face's appearance (as `label` chooses them).
	std::set<int64_t> trainFrames;
	// Labelling folders (frame_NNNNNN.png with .pts, as `label` writes them) whose
	// frames are trained on too, and not scored; .pts coordinates times addScale.
	std::vector<fs::path> add;
	double addScale = 1;
	// The annotated frames scored (those not trained on): [scoreFrom, scoreTo],
	// scoreTo < 0: to the last. Tracking runs from frame 0 to the last scored.
	int64_t scoreFrom = 0, scoreTo = -1;
	std::array<int, 2> iod{ 36, 45 }; // the points whose distance normalises errors
	FaceModelOptions model;
	TrackerOptions tracker;
};

struct VideoEvaluation {
	FaceModel model;
	std::set<int64_t> training; // the frames trained on
	TrackStats stats;
	ErrorStats errors;                 // per scored frame, in inter-ocular distances
	std::vector<int64_t> scoredFrames; // the frame of each error
	std::vector<double> confidence;    // the tracker's, per scored frame
	ConfidenceCalibration calibration; // at the tracker's lost-fit threshold
	// The shape model's reach: each scored frame's annotation projected onto
	// the model (pose and b_s, then b_s clamped to the limit the fitters keep),
	// in inter-ocular distances. An estimate of the floor under any fitter on
	// this model (the nearest shape the model can make may be a little nearer):
	// the tracker's error well above it is the fitter's.
	ErrorStats reach;
	// The part of the tracker's and of the reach's errors that is a constant
	// offset per point over the scored frames (in inter-ocular distances).
	ConstantOffset offset;
	ConstantOffset reachOffset;
};

// Errors: the annotation's and the video's, and InvalidArgument for --iod
// points the annotation does not have.
Result<VideoEvaluation> evaluateVideoTracking(const std::string &videoUri,
                                              const AnnotatedFrames &truth,
                                              const VideoEvaluationOptions &options);

// Takes by their 1-based position in the corpus, first to last inclusive.
struct TakeRange {
	int first = 0, last = 0; // 0, 0: not given

	bool empty() const { return first == 0 && last == 0; }
};

struct CorpusEvaluationOptions {
	int trainCount = 30;
	int holdout = 2; // the corpus's last takes, tracked and scored
	// An explicit split instead (the tracking issue's synthetic protocol: train
	// on frames n/4 and 3n/4 of takes 1-15, score takes 21-30). trainTakes, when
	// given, replaces "all but the held-out takes"; trainAt, when not empty,
	// trains on the frame at each fraction of each training take (frame
	// floor(f * n) of a take of n frames) instead of trainCount frames picked to
	// cover the shapes; scoreTakes, when given, replaces the last `holdout`.
	TakeRange trainTakes, scoreTakes;
	std::vector<double> trainAt;
	FaceModelOptions model;
};

// The single point farthest from the truth: a blink's eyelid can be pixels off
// while its frame's mean error is small.
struct WorstPoint {
	double error = 0; // pixels
	std::string take;
	int64_t frame = -1;
	int point = -1;
};

struct CorpusEvaluation {
	FaceModel model;
	std::vector<std::string> trainingFrames;   // take:frame names
	std::map<std::string, ErrorStats> perTake; // pixels
	ErrorStats errors;                         // every held-out frame, pixels
	WorstPoint worstPoint;
	// The shape model's reach (as VideoEvaluation's, in pixels) and its worst point.
	ErrorStats reach;
	WorstPoint reachWorstPoint;
	TrackStats stats;
};

// Errors: the corpus's; InvalidArgument for a split that trains on nothing,
// scores nothing, names takes the corpus does not have, overlaps the training
// and scored takes, or a fraction outside [0, 1).
Result<CorpusEvaluation> evaluateCorpusTracking(const fs::path &corpusDir,
                                                const CorpusEvaluationOptions &options);

} // namespace th
