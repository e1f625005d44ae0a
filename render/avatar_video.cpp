#include "render/avatar_video.h"

#include <cmath>
#include <numbers>

namespace th {

Result<std::unique_ptr<AvatarVideo>> AvatarVideo::create(const FaceModel &model,
                                                         const AvatarVideoOptions &options)
{
	std::unique_ptr<AvatarVideo> v(new AvatarVideo(options));
	const bool generated = options.avatar.empty() || options.avatar == "default";
	const std::string source = generated ? "the default avatar" : options.avatar;
	Result<AvatarMesh> mesh = generated ? FaceAvatar::defaultMesh(model, options.generator)
	                                    : loadAvatarMesh(options.avatar);
	if (!mesh)
		return mesh.error();
	EglOptions egl;
	egl.platform = options.eglPlatform;
	Result<std::unique_ptr<EglContext>> context = EglContext::create(egl);
	if (!context)
		return context.error();
	v->context_ = std::move(*context);
	FaceAvatarOptions o;
	o.render = options.render;
	o.render.closeUp = options.framing == "face";
	o.rbf = options.rbf;
	Result<std::unique_ptr<FaceAvatar>> avatar =
	        FaceAvatar::create(*v->context_, model, std::move(*mesh), source, o);
	if (!avatar)
		return avatar.error();
	v->avatar_ = std::move(*avatar);
	return v;
}

Status AvatarVideo::renderTrack(const FaceModel &model, const ParameterTrack &track,
                                bool trackedPose, FrameSink &sink)
{
	if (trackedPose && track.pose.size() != track.frames())
		return Error{ ErrorCode::InvalidArgument,
			      "a tracked pose for " + std::to_string(track.frames()) +
			              " frames is needed, the trajectory has " +
			              std::to_string(track.pose.size()) };
	for (size_t f = 0; f < track.frames(); ++f) {
		bs_ = track.bs.row(static_cast<Eigen::Index>(f)).transpose();
		ba_ = track.ba.row(static_cast<Eigen::Index>(f)).transpose();
		model.shapeNormalisedImage(ba_, texture_, scratch_);
		const glm::mat4 pose = trackedPose
		                               ? this->trackedPose(track.pose[f])
		                               : sweepPose(track.times[f] - track.times.front());
		if (Status s = render(bs_, texture_, pose, frame_); !s)
			return s.error().withContext("frame " + std::to_string(f));
		if (Status w = sink.writeFrame(frame_); !w)
			return w;
	}
	return {};
}

glm::mat4 AvatarVideo::sweepPose(double t, double amplitudeDeg, double periodSeconds)
{
	const double yaw =
	        periodSeconds > 0
	                ? amplitudeDeg * std::sin(2 * std::numbers::pi * t / periodSeconds)
	                : amplitudeDeg;
	return poseMatrix(yaw, 0, 0, glm::vec3(0.0f));
}

} // namespace th
