#pragma once

// What one tracked, labelled take contributes to the codebook (Section 4): its
// face-space curve (Hermite trajectory of its frames the tracker was sure of),
// its phone segments, the samples of each segment the similarity matrix is
// built from, and the running statistics. Read and checked whole before the
// codebook takes any of it, so that a take that fails leaves the codebook as it
// was.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "capture/corpus.h"
#include "platform/error.h"
#include "synth/codebook.h"
#include "tracking/face_model.h"

namespace th {

struct LoadedTake {
	enum class Skip { None, NoParams, NoLabels, Lost } skip = Skip::None;
	CodebookTake take;
	std::vector<PhoneSegment> segments; // take index filled in when appended
	Eigen::MatrixXd samples;            // segments x dims * kSimilaritySamples
	Eigen::VectorXd sum;
	Eigen::VectorXd sumSq;
	Eigen::Vector4d poseSum = Eigen::Vector4d::Zero();
	int64_t frames = 0;
	int clamped = 0;
	int dropped = 0;
	std::string warning;
};

// The take `id` of `corpus`, or a LoadedTake with `skip` set (and `warning`)
// when it has no trajectory or labels, or the tracker lost it throughout.
Result<LoadedTake> loadCodebookTake(const Corpus &corpus, const FaceModel &model,
                                    const std::string &id, const CodebookOptions &options);

} // namespace th
