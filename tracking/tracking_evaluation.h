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

// The mean distance between corresponding points of two shapes of `points` points.
double meanPointError(const double *a, const double *b, int points);

struct VideoEvaluationOptions {
	int trainCount = 30;
	std::array<int, 2> iod{ 36, 45 }; // the points whose distance normalises errors
	FaceModelOptions model;
};

struct VideoEvaluation {
	FaceModel model;
	std::set<int64_t> training; // the frames trained on
	TrackStats stats;
	ErrorStats errors; // per scored frame, in inter-ocular distances
};

// Errors: the annotation's and the video's, and InvalidArgument for --iod
// points the annotation does not have.
Result<VideoEvaluation> evaluateVideoTracking(const std::string &videoUri,
                                              const AnnotatedFrames &truth,
                                              const VideoEvaluationOptions &options);

struct CorpusEvaluationOptions {
	int trainCount = 30;
	int holdout = 2; // the corpus's last takes, tracked and scored
	FaceModelOptions model;
};

struct CorpusEvaluation {
	FaceModel model;
	std::vector<std::string> trainingFrames;   // take:frame names
	std::map<std::string, ErrorStats> perTake; // pixels
	ErrorStats errors;                         // every held-out frame, pixels
	TrackStats stats;
};

Result<CorpusEvaluation> evaluateCorpusTracking(const fs::path &corpusDir,
                                                const CorpusEvaluationOptions &options);

} // namespace th
