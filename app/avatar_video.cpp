#include "app/avatar_video.h"

#include <cmath>
#include <numbers>

namespace th::cli {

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

glm::mat4 AvatarVideo::sweepPose(double t, double amplitudeDeg, double periodSeconds)
{
	const double yaw =
	        periodSeconds > 0
	                ? amplitudeDeg * std::sin(2 * std::numbers::pi * t / periodSeconds)
	                : amplitudeDeg;
	return poseMatrix(yaw, 0, 0, glm::vec3(0.0f));
}

void addAvatarOptions(CLI::App &cmd, AvatarVideoOptions &o)
{
	cmd.add_option("--avatar", o.avatar,
	               "The avatar: \"default\" (generated for the model, as `talkinghead "
	               "avatar` makes it) or a .glb/.gltf/.obj file with its correspondence")
	        ->capture_default_str();
	cmd.add_option("--avatar-width", o.render.width, "Avatar frame width")
	        ->capture_default_str()
	        ->check(CLI::Range(16, 4096));
	cmd.add_option("--avatar-height", o.render.height, "Avatar frame height")
	        ->capture_default_str()
	        ->check(CLI::Range(16, 4096));
	cmd.add_option("--framing", o.framing,
	               "bust (the whole avatar in the picture) or face (a close-up of the face)")
	        ->capture_default_str()
	        ->check(CLI::IsMember({ "bust", "face" }));
	cmd.add_option("--msaa", o.render.samples, "Multisampling: 1 (off) or 4 (about 2x slower)")
	        ->capture_default_str()
	        ->check(CLI::IsMember({ 1, 4 }));
	cmd.add_option("--yaw", o.yawDeg,
	               "Head yaw, degrees: the amplitude of a slow sweep (+/-), or a fixed "
	               "turn with --yaw-period 0")
	        ->capture_default_str()
	        ->check(CLI::Range(-89.0, 89.0));
	cmd.add_option("--yaw-period", o.yawPeriod, "Period of the yaw sweep, seconds (0: fixed)")
	        ->capture_default_str()
	        ->check(CLI::NonNegativeNumber);
	cmd.add_option("--rbf-sigma", o.rbf.sigma,
	               "phi(r) = exp(-r / sigma) of Eq. (5), mesh units (0: 64 reference pixels)")
	        ->capture_default_str()
	        ->check(CLI::NonNegativeNumber);
	cmd.add_option("--egl", o.eglPlatform,
	               "EGL platform: auto (a GPU device, then Mesa surfaceless), device, "
	               "surfaceless")
	        ->capture_default_str()
	        ->check(CLI::IsMember({ "auto", "device", "surfaceless" }));
}

} // namespace th::cli
