#pragma once

// A face-space trajectory to render: b_s and b_a per frame, with the tracker's
// pose when it comes from tracking. Read from the CSV that `synth --params-out`
// writes (frame,time,bs0..,ba0..) or from a take's `track.params`.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "platform/error.h"
#include "platform/file.h"
#include "tracking/face_model.h"
#include "tracking/similarity_transform.h"

namespace th {

struct ParameterTrack {
	double fps = 0;
	std::vector<double> times;             // seconds, one per frame
	Eigen::MatrixXd bs;                    // frames x t_s
	Eigen::MatrixXd ba;                    // frames x t_a
	std::vector<SimilarityTransform> pose; // empty, or one per frame (tracked)

	size_t frames() const { return times.size(); }
};

// The CSV's header must name bs0..bs{t_s-1} then ba0..ba{t_a-1} for the
// model's t_s and t_a; track.params must have been made with `model`
// (fingerprint). Errors name the file and the fault.
Result<ParameterTrack> readParameterTrack(const fs::path &path, const FaceModel &model);

// The CSV form: "frame,time,bs0,..,ba0,.." and a row per frame.
std::string parameterCsv(const std::vector<double> &times, const Eigen::MatrixXd &params,
                         int shapeParams);

} // namespace th
