#pragma once

// A take's tracked face-space trajectory as a curve in time (Section 4): the
// frames of track.params on the take's audio clock (the clock of its labels),
// only those the tracker was confident about, through a Hermite curve. The
// codebook builds on it and the synthesis evaluation compares with it.

#include <string>

#include <Eigen/Core>

#include "capture/corpus.h"
#include "platform/error.h"
#include "synth/hermite_trajectory.h"
#include "tracking/face_model.h"

namespace th {

struct TakeCurve {
	HermiteTrajectory curve;
	Eigen::MatrixXd values;    // kept frames x (t_s + t_a): b_s then b_a
	Eigen::MatrixXd pose;      // kept frames x 4, as FaceTrajectory::pose
	double start = 0, end = 0; // times of the first and last kept frame, seconds
	// Frames left out: below the confidence threshold, or with the timestamp of
	// the frame before (two nodes of a curve cannot share a time).
	int dropped = 0;
};

// Reads `paramsName` of take `id` (made with `model`) and the take's frames.csv.
// Errors name the file and the fault: another model's trajectory, a frame not
// in frames.csv. A take with no frame of confidence `minConfidence` or more (a
// take the tracker lost throughout) gives an empty curve: `values` has no rows.
Result<TakeCurve> loadTakeCurve(const Corpus &corpus, const FaceModel &model, const std::string &id,
                                const std::string &paramsName, double minConfidence);

} // namespace th
