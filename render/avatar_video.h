#pragma once

// The 2.5D avatar of Section 5.1 for the commands that make video of it
// (`synth --avatar`, `render`): the avatar (the project's default, generated
// for the model, or a file), bound to the model's reference frame, deformed by
// Eqs. (4)-(5), textured with each frame's shape-normalised image, posed, and
// drawn offscreen through EGL.

#include <memory>
#include <string>

#include <Eigen/Core>
#include <glm/glm.hpp>
#include <opencv2/core.hpp>

#include "platform/error.h"
#include "render/avatar_generator.h"
#include "render/avatar_mesh.h"
#include "render/avatar_renderer.h"
#include "render/egl_context.h"
#include "render/face_avatar.h"
#include "render/frame_sink.h"
#include "render/rbf_deformer.h"
#include "tracking/face_model.h"
#include "tracking/parameter_track.h"

namespace th {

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

class AvatarVideo
{
public:
	// Errors name the avatar file (or "the default avatar") and the fault: a
	// mesh that does not parse, a correspondence for another landmark count,
	// no EGL context.
	static Result<std::unique_ptr<AvatarVideo>> create(const FaceModel &model,
	                                                   const AvatarVideoOptions &options);

	// One frame (FaceAvatar::render).
	Status render(const Eigen::VectorXd &bs, const cv::Mat &shapeNormalised,
	              const glm::mat4 &pose, cv::Mat &out)
	{
		return avatar_->render(bs, shapeNormalised, pose, out);
	}

	// Every frame of `track` (a trajectory in `model`'s face space: the shape
	// parameters deform the avatar, the appearance parameters' shape-normalised
	// image textures it) to `sink`. Posed by the track's tracked pose when
	// `trackedPose` (retargeting a recorded performance; the track must have one),
	// else by the sweep from the track's first time. Errors name the frame.
	Status renderTrack(const FaceModel &model, const ParameterTrack &track, bool trackedPose,
	                   FrameSink &sink);

	// Pose for synthesis: a slow yaw sweep of +/- `amplitudeDeg` with the given
	// period (seconds); period 0: a fixed yaw of `amplitudeDeg`.
	static glm::mat4 sweepPose(double t, double amplitudeDeg, double periodSeconds);
	glm::mat4 sweepPose(double t) const
	{
		return sweepPose(t, options_.yawDeg, options_.yawPeriod);
	}
	// Pose for retargeting a tracked face (FaceAvatar::trackedPose).
	glm::mat4 trackedPose(const SimilarityTransform &pose) const
	{
		return avatar_->trackedPose(pose);
	}

	const std::string &glRenderer() const { return context_->glRenderer(); }
	cv::Size size() const { return { options_.render.width, options_.render.height }; }

private:
	explicit AvatarVideo(const AvatarVideoOptions &options) : options_(options) {}

	AvatarVideoOptions options_;
	std::unique_ptr<EglContext> context_; // before avatar_: destroyed after it
	std::unique_ptr<FaceAvatar> avatar_;
	// renderTrack's per-frame buffers.
	Eigen::VectorXd bs_, ba_;
	cv::Mat texture_, frame_;
	std::vector<float> scratch_;
};

} // namespace th
