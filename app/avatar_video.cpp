#include "app/avatar_video.h"

#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "platform/log.h"

namespace th::cli {

TH_LOG_DEFINE_CATEGORY(AvatarVideo)

namespace {

// Reference-frame pixels at the face's outline that are not used as texture.
constexpr int kRimPixels = 3;

} // namespace

Result<AvatarMesh> AvatarVideo::defaultAvatar(const FaceModel &model, const AvatarOptions &options)
{
	const PiecewiseAffineWarp &warp = model.warp();
	AvatarOptions o = options;
	// The head and neck take the skin of the face's rim (the mean appearance in
	// a band inside the mask's edge), so that the seam between the dynamic
	// texture and the static material is not a change of colour.
	cv::Mat mean;
	std::vector<float> scratch;
	model.shapeNormalisedImage(Eigen::VectorXd::Zero(model.appearance().numParams()), mean,
	                           scratch);
	cv::Mat inner;
	cv::erode(warp.mask(), inner, cv::Mat(), cv::Point(-1, -1), 6);
	cv::Mat rim = warp.mask() & ~inner;
	if (cv::countNonZero(rim) > 0) {
		const cv::Scalar bgr = cv::mean(mean, rim);
		o.skinRgb = cv::Vec3f(static_cast<float>(bgr[2] / 255),
		                      static_cast<float>(bgr[1] / 255),
		                      static_cast<float>(bgr[0] / 255));
	}
	return generateAvatar(warp.reference(), warp.mask().size(), model.pointScheme(), o);
}

Result<std::unique_ptr<AvatarVideo>> AvatarVideo::create(const FaceModel &model,
                                                         const AvatarVideoOptions &options)
{
	std::unique_ptr<AvatarVideo> v(new AvatarVideo(model, options));
	const bool generated = options.avatar.empty() || options.avatar == "default";
	const std::string source = generated ? "the default avatar" : options.avatar;
	Result<AvatarMesh> mesh = generated ? defaultAvatar(model, options.generator)
	                                    : loadAvatarMesh(options.avatar);
	if (!mesh)
		return mesh.error();
	v->mesh_ = std::move(*mesh);

	const PiecewiseAffineWarp &warp = model.warp();
	Result<AvatarBinding> binding =
	        AvatarBinding::create(v->mesh_, warp.reference(), warp.mask().size(), source);
	if (!binding)
		return binding.error();
	v->binding_ = std::move(*binding);
	Result<RbfDeformer> deformer = RbfDeformer::create(v->mesh_, v->binding_, options.rbf);
	if (!deformer)
		return deformer.error().withContext(source);
	v->deformer_ = std::move(*deformer);

	EglOptions egl;
	egl.platform = options.eglPlatform;
	Result<std::unique_ptr<EglContext>> context = EglContext::create(egl);
	if (!context)
		return context.error();
	v->context_ = std::move(*context);

	// Along the jaw line the outermost pixels of the reference frame straddle
	// the face's outline (the landmarks sit on it), so they carry background:
	// the texture takes them, like the margin beyond the mask, from the face
	// just inside. The upper edge (the brows' arch) lies within the skin and stays.
	cv::Mat faceMask = warp.mask().clone(), eroded;
	cv::erode(warp.mask(), eroded, cv::Mat(), cv::Point(-1, -1), kRimPixels);
	const cv::Rect box = cv::boundingRect(warp.mask());
	const int below = box.y + box.height / 8; // under the brows' arch
	eroded.rowRange(below, faceMask.rows).copyTo(faceMask.rowRange(below, faceMask.rows));
	RenderOptions render = options.render;
	render.closeUp = options.framing == "face";
	Result<std::unique_ptr<AvatarRenderer>> renderer = AvatarRenderer::create(
	        *v->context_, v->mesh_, v->binding_.texCoords(), faceMask, render);
	if (!renderer)
		return renderer.error().withContext(source);
	v->renderer_ = std::move(*renderer);

	// b_s lives in the shape model's frame; Eq. (4) wants the reference frame's
	// pixels, where the mean shape is warp().reference().
	v->modelToReference_ = alignSimilarity(model.shape().mean(), warp.reference());
	v->shape_.resize(model.shape().mean().size());
	v->reference_.resize(model.shape().mean().size());
	v->displacements_.resize(static_cast<size_t>(3 * v->binding_.numPoints()));
	v->positions_.resize(3 * v->mesh_.numVertices());
	TH_LOG(AvatarVideo, Info) << source << ": " << v->mesh_.numVertices() << " vertices, "
	                          << v->deformer_.interpolatedVertices().size()
	                          << " interpolated face vertices, sigma " << v->deformer_.sigma()
	                          << " mesh units; " << v->context_->renderer();
	return v;
}

Status AvatarVideo::render(const Eigen::VectorXd &bs, const cv::Mat &shapeNormalised,
                           const glm::mat4 &pose, cv::Mat &out)
{
	const ShapeModel &shape = model_.shape();
	if (bs.size() != shape.numParams())
		return Error{ ErrorCode::InvalidArgument,
			      "avatar: " + std::to_string(bs.size()) +
			              " shape parameters, the model has " +
			              std::to_string(shape.numParams()) };
	shape_.noalias() = shape.components() * bs;
	shape_ += shape.mean();
	modelToReference_.apply(shape_.data(), reference_.data(), shape.numPoints());
	binding_.displacements(reference_, displacements_.data());  // Eq. (4)
	deformer_.deform(displacements_.data(), positions_.data()); // Eq. (5)
	return renderer_->render(positions_.data(), shapeNormalised, pose, out);
}

glm::mat4 AvatarVideo::sweepPose(double t, double amplitudeDeg, double periodSeconds)
{
	const double yaw =
	        periodSeconds > 0
	                ? amplitudeDeg * std::sin(2 * std::numbers::pi * t / periodSeconds)
	                : amplitudeDeg;
	return poseMatrix(yaw, 0, 0, glm::vec3(0.0f));
}

glm::mat4 AvatarVideo::trackedPose(const Similarity &pose) const
{
	// Image pixels to mesh units: image -> model frame at the mean pose's scale,
	// model frame -> reference frame, reference frame -> mesh.
	const double meshPerImagePixel = binding_.meshUnitsPerPixel() * modelToReference_.scale() /
	                                 model_.meanPose().scale();
	return poseFromSimilarity(pose, model_.meanPose(), meshPerImagePixel);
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
