#pragma once

// Assembling a training set (images with their landmarks) and training the face
// model: shared by `train` and `eval track`.

#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "platform/error.h"
#include "platform/file.h"
#include "tracking/face_model.h"

namespace th {

struct TrainingSet {
	std::vector<cv::Mat> images; // BGR
	std::vector<ShapeVector> shapes;
	std::vector<std::string> names; // for messages: file stem or take:frame
};

// Image files (png, jpg, jpeg, ppm, pgm, bmp) in `images` paired by file stem
// with `.pts` files in `landmarks`; coordinates multiplied by `scale`.
Result<TrainingSet> loadImageFolder(const fs::path &images, const fs::path &landmarks,
                                    double scale = 1);

using TakeFrame = std::pair<std::string, int64_t>; // take id, frame index

// Frames of a corpus with the landmarks stored in each take's landmarks.csv.
Result<TrainingSet> loadCorpusFrames(const fs::path &corpus, const std::vector<TakeFrame> &frames);

// `count` frames of the given takes that cover the range of their landmark
// shapes (farthest-point sampling of the pose-normalised shapes).
Result<std::vector<TakeFrame>> pickCorpusFrames(const fs::path &corpus,
                                                const std::vector<std::string> &takes, int count);

// "s0001:10,s0002:40" or a file of "take frame" lines.
Result<std::vector<TakeFrame>> parseFrameList(const std::string &spec);

// Trains the model and, when the detector finds the training faces, the
// relation from its box to the pose.
// Adds the labelled frames of a labelling folder (`label`'s: frame PNGs with
// .pts beside them; frames without a .pts are skipped) to `set`, named
// "DIR/stem". Errors: a folder without labelled frames, or whose point count
// differs from the set's.
Status addLabellingFolder(TrainingSet &set, const fs::path &dir, double scale = 1);

// With `mapPredictor` (and the detector prior) it also maps dlib's
// landmark predictor's points to the set's markup, for restarting lost fits;
// that loads the 100 MB predictor (about half a second), so it is asked for.
Result<FaceModel> trainFaceModel(const TrainingSet &set, const FaceModelOptions &options,
                                 bool learnDetectorPrior, bool mapPredictor = false);

} // namespace th
