#pragma once

// Videos with hand-annotated frames (FGNET's talking face, or any video with
// .pts files named by frame number), as the tracking evaluation and the
// tracking benchmark read them: the ground truth, and a training set chosen
// among the annotated frames the way `label` chooses frames to label.

#include <cstdint>
#include <map>
#include <set>
#include <string>

#include "platform/error.h"
#include "platform/file.h"
#include "tracking/similarity_transform.h"
#include "tracking/training_set.h"

namespace th {

using AnnotatedFrames = std::map<int64_t, ShapeVector>;

// The frame number a file stem ends with (franck_00012 -> 12); -1 when it
// ends in no digit, or in more than 12.
int64_t trailingFrameNumber(const std::string &stem);

// Every .pts file in `dir` whose stem ends in a frame number, its coordinates
// times `scale`. The files must agree on the point count; errors name the file.
// A folder with no such file is an error.
Result<AnnotatedFrames> readAnnotatedFrames(const fs::path &dir, double scale = 1);

struct AnnotatedTrainingSet {
	TrainingSet set;          // names are the frame numbers
	std::set<int64_t> frames; // the frames chosen
};

// `count` of the annotated frames of `videoUri`, chosen to cover the face's
// appearance (CoveringFrameSelector with dlib's face detector), with their
// ground truth. Only frames up to the last annotated one are read.
Result<AnnotatedTrainingSet> chooseAnnotatedTrainingSet(const std::string &videoUri,
                                                        const AnnotatedFrames &truth, int count);

// The annotated frames `frames` of `videoUri` with their ground truth, as a
// training set: the evaluation protocol's fixed frames. Errors: a frame that is
// not annotated, or that the video does not have.
Result<AnnotatedTrainingSet> annotatedTrainingSet(const std::string &videoUri,
                                                  const AnnotatedFrames &truth,
                                                  const std::set<int64_t> &frames);

// `count` frames spread evenly over [first, last], both ends included:
// first + round(k (last - first) / (count - 1)), k = 0 .. count - 1 (one: first).
std::set<int64_t> evenlySpacedFrames(int64_t first, int64_t last, int count);

} // namespace th
