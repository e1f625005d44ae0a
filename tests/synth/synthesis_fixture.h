#pragma once

// Small codebooks whose right answers are known, for the synthesis tests: a
// "talker" whose face-space trajectory is a fixed function of the phones (each
// phone's target, pulled towards its neighbours' targets), written as hand-made
// takes (take.json, frames.csv, phones.lab, track.params) of a temporary corpus
// and built into a Codebook with the tracking tests' procedural face model.

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "platform/error.h"
#include "platform/file.h"
#include "platform/htk_label.h"
#include "synth/codebook.h"
#include "tracking/face_model.h"

namespace th::test {

inline constexpr double kTestFps = 25.0;

// Labels from (phone, seconds) pairs, contiguous from 0.
std::vector<Label> labels(const std::vector<std::pair<std::string, double>> &phones);
// Labels from a phone string ("sil m aa p sil"), every phone `seconds` long.
std::vector<Label> labels(const std::string &phones, double seconds = 0.2);

struct SyntheticTalker {
	// target.row(phone index): the phone's own face-space value.
	Eigen::MatrixXd target;
	// How far a phone's trajectory is pulled towards its neighbours' targets: at
	// relative position u it is target[p] + context * ((1-u) target[left] + u target[right]).
	double context = 0.4;

	// A talker for `model`'s face space, targets within about one standard
	// deviation of each parameter.
	static SyntheticTalker forModel(const FaceModel &model);

	// The face-space value at `seconds` in an utterance with these labels (sil
	// beyond the ends); the right answer of a synthesis of them.
	Eigen::VectorXd value(const std::vector<Label> &phones, double seconds) const;
};

// A corpus in `dir` with one take per label sequence ("t000", "t001", ...), the
// trajectory `talker` follows sampled at kTestFps, made with `model`.
Status writeCorpus(const fs::path &dir, const FaceModel &model, const SyntheticTalker &talker,
                   const std::vector<std::vector<Label>> &takes);

// writeCorpus then Codebook::build.
Result<Codebook> buildCodebook(const fs::path &dir, const FaceModel &model,
                               const SyntheticTalker &talker,
                               const std::vector<std::vector<Label>> &takes);

} // namespace th::test
