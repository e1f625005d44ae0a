#pragma once

// The 2.5D avatar of Section 5.1 for the commands that make video of it
// (`synth --avatar`, `render`): the avatar (the project's default, generated
// for the model, or a file), bound to the model's reference frame, deformed by
// Eqs. (4)-(5), textured with each frame's shape-normalised image, posed, and
// drawn offscreen through EGL.

#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <glm/glm.hpp>
#include <opencv2/core.hpp>

#include "platform/error.h"
#include "render/avatar_binding.h"
#include "render/avatar_generator.h"
#include "render/avatar_mesh.h"
#include "render/avatar_renderer.h"
#include "render/egl_context.h"
#include "render/rbf_deformer.h"
#include "tracking/face_model.h"

namespace th::cli {

struct AvatarVideoOptions {
	// "default" (generated for the model) or a .glb/.gltf/.obj file.
	std::string avatar = "default";
	RenderOptions render;
	RbfOptions rbf;
	AvatarOptions generator;
	std::string eglPlatform = "auto";
	// Pose for synthesis (Section 5.1: independent of the synthesis parameters):
	// a yaw sweep of +/- yawDeg over yawPeriod seconds; period 0: a fixed yaw.
	double yawDeg = 0;
	double yawPeriod = 6;
	std::string framing = "bust"; // or "face": RenderOptions::closeUp
};

// --avatar, --avatar-width/height, --framing, --msaa, --yaw, --yaw-period,
// --rbf-sigma, --egl: shared by the commands that render the avatar.
void addAvatarOptions(CLI::App &cmd, AvatarVideoOptions &options);

class AvatarVideo
{
public:
	// Errors name the avatar file (or "the default avatar") and the fault: a
	// mesh that does not parse, a correspondence for another landmark count,
	// no EGL context.
	static Result<std::unique_ptr<AvatarVideo>> create(const FaceModel &model,
	                                                   const AvatarVideoOptions &options);

	// The default avatar for `model`: the generator's mesh adapted to its mean
	// shape, skin coloured like the mean appearance near the face's edge.
	static Result<AvatarMesh> defaultAvatar(const FaceModel &model,
	                                        const AvatarOptions &options = {});

	// One frame: b_s (pose-free, the model's shape parameters) deforms the mesh,
	// `shapeNormalised` (the model's reference frame, CV_8UC3) textures its face,
	// `pose` places it. `out` is reused (no allocation per frame).
	Status render(const Eigen::VectorXd &bs, const cv::Mat &shapeNormalised,
	              const glm::mat4 &pose, cv::Mat &out);

	// Pose for synthesis: a slow yaw sweep of +/- `amplitudeDeg` with the given
	// period (seconds), 0 amplitude: facing the camera.
	static glm::mat4 sweepPose(double t, double amplitudeDeg, double periodSeconds);
	glm::mat4 sweepPose(double t) const
	{
		return sweepPose(t, options_.yawDeg, options_.yawPeriod);
	}
	// Pose for retargeting a tracked face: its similarity relative to the
	// model's mean pose (in-plane rotation, scale, translation).
	glm::mat4 trackedPose(const Similarity &pose) const;

	const AvatarMesh &mesh() const { return mesh_; }
	const std::string &renderer() const { return context_->renderer(); }
	cv::Size size() const { return { options_.render.width, options_.render.height }; }

private:
	AvatarVideo(const FaceModel &model, const AvatarVideoOptions &options)
	        : model_(model), options_(options)
	{}

	const FaceModel &model_;
	AvatarVideoOptions options_;
	AvatarMesh mesh_;
	AvatarBinding binding_;
	RbfDeformer deformer_;
	std::unique_ptr<EglContext> context_;
	std::unique_ptr<AvatarRenderer> renderer_;
	Similarity modelToReference_;
	// Per-frame buffers, sized once.
	ShapeVector shape_;     // model frame
	ShapeVector reference_; // reference-frame pixels
	std::vector<float> displacements_;
	std::vector<float> positions_;
};

} // namespace th::cli
