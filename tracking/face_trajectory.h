#pragma once

// A take encoded in face space (Section 4): per frame, the pose, b_s, b_a and
// the tracker's confidence. Stored with each take as `track.params`, a
// versioned, checksummed array file that names the model it was made with, so a
// codebook never mixes trajectories of different face spaces.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "platform/error.h"
#include "platform/file.h"
#include "tracking/face_model.h"

namespace th {

struct FaceTrajectory {
	uint32_t modelFingerprint = 0;
	double fps = 0;
	std::vector<int64_t> frame;
	std::vector<float> confidence;
	Eigen::MatrixXd pose; // frames x 4: a, b, tx, ty
	Eigen::MatrixXd bs;   // frames x t_s
	Eigen::MatrixXd ba;   // frames x t_a

	size_t frames() const { return frame.size(); }
	void resize(size_t frames, int shapeParams, int appearanceParams);
	void set(size_t row, int64_t frameIndex, float conf, const FaceEncoding &e);
	FaceEncoding encoding(size_t row) const;
};

Result<FaceTrajectory> readFaceTrajectory(const fs::path &path);
Status writeFaceTrajectory(const fs::path &path, const FaceTrajectory &t);

// The model's view: refuse trajectories made with another model.
Status checkTrajectoryModel(const FaceTrajectory &t, const FaceModel &model, const fs::path &path);

} // namespace th
