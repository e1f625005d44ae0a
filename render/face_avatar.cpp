#include "render/face_avatar.h"

#include <opencv2/imgproc.hpp>

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(FaceAvatar)

Result<AvatarMesh> FaceAvatar::defaultMesh(const FaceModel &model, const AvatarOptions &options)
{
	const PiecewiseAffineWarp &warp = model.warp();
	AvatarOptions o = options;
	cv::Mat mean;
	std::vector<float> scratch;
	model.shapeNormalisedImage(Eigen::VectorXd::Zero(model.appearance().numParams()), mean,
	                           scratch);
	cv::Mat inner;
	cv::erode(warp.mask(), inner, cv::Mat(), cv::Point(-1, -1), 6);
	const cv::Mat rim = warp.mask() & ~inner;
	if (cv::countNonZero(rim) > 0) {
		const cv::Scalar bgr = cv::mean(mean, rim);
		o.skinRgb = cv::Vec3f(static_cast<float>(bgr[2] / 255),
		                      static_cast<float>(bgr[1] / 255),
		                      static_cast<float>(bgr[0] / 255));
	}
	return generateAvatar(warp.reference(), warp.mask().size(), model.pointScheme(), o);
}

Result<std::unique_ptr<FaceAvatar>> FaceAvatar::create(EglContext &context, const FaceModel &model,
                                                       AvatarMesh mesh, const std::string &source,
                                                       const FaceAvatarOptions &options)
{
	std::unique_ptr<FaceAvatar> a(new FaceAvatar(model));
	a->mesh_ = std::move(mesh);
	const PiecewiseAffineWarp &warp = model.warp();
	Result<AvatarBinding> binding =
	        AvatarBinding::create(a->mesh_, warp.reference(), warp.mask().size(), source);
	if (!binding)
		return binding.error();
	a->binding_ = std::move(*binding);
	Result<RbfDeformer> deformer = RbfDeformer::create(a->mesh_, a->binding_, options.rbf);
	if (!deformer)
		return deformer.error().withContext(source);
	a->deformer_ = std::move(*deformer);

	// Along the jaw line the outermost pixels of the reference frame straddle
	// the face's outline (the landmarks sit on it), so they carry background:
	// the texture takes them, like the margin beyond the mask, from the face
	// just inside. The upper edge (the brows' arch) lies within the skin and
	// stays.
	cv::Mat faceMask = warp.mask().clone();
	if (options.rimPixels > 0) {
		cv::Mat eroded;
		cv::erode(warp.mask(), eroded, cv::Mat(), cv::Point(-1, -1), options.rimPixels);
		const cv::Rect box = cv::boundingRect(warp.mask());
		const int below = box.y + box.height / 8;
		eroded.rowRange(below, faceMask.rows)
		        .copyTo(faceMask.rowRange(below, faceMask.rows));
	}
	Result<std::unique_ptr<AvatarRenderer>> renderer = AvatarRenderer::create(
	        context, a->mesh_, a->binding_.texCoords(), faceMask, options.render);
	if (!renderer)
		return renderer.error().withContext(source);
	a->renderer_ = std::move(*renderer);

	// b_s lives in the shape model's frame; Eq. (4) wants the reference frame's
	// pixels, where the mean shape is warp().reference().
	a->modelToReference_ = alignSimilarity(model.shape().mean(), warp.reference());
	a->shape_.resize(model.shape().mean().size());
	a->reference_.resize(model.shape().mean().size());
	a->displacements_.resize(static_cast<size_t>(3 * a->binding_.numPoints()));
	a->positions_.resize(3 * a->mesh_.numVertices());
	TH_LOG(FaceAvatar, Info) << source << ": " << a->mesh_.numVertices() << " vertices, "
	                         << a->deformer_.interpolatedVertices().size()
	                         << " interpolated face vertices, sigma " << a->deformer_.sigma()
	                         << " mesh units; " << context.glRenderer();
	return a;
}

Status FaceAvatar::render(const Eigen::VectorXd &bs, const cv::Mat &shapeNormalised,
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

glm::mat4 FaceAvatar::trackedPose(const SimilarityTransform &pose) const
{
	// Image pixels to mesh units: image -> model frame at the mean pose's scale,
	// model frame -> reference frame, reference frame -> mesh.
	const double meshPerImagePixel = binding_.meshUnitsPerPixel() * modelToReference_.scale() /
	                                 model_.meanPose().scale();
	return poseFromSimilarity(pose, model_.meanPose(), meshPerImagePixel);
}

} // namespace th
