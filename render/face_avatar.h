#pragma once

// A face model's avatar (Section 5.1): an avatar mesh bound to the model's
// reference frame, deformed per frame by the model's shape parameters through
// Eqs. (4)-(5), its face textured with the frame's shape-normalised image, posed
// and drawn offscreen. What `synth --avatar` and `render` draw each frame.

#include <memory>
#include <string>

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

namespace th {

struct FaceAvatarOptions {
	RenderOptions render;
	RbfOptions rbf;
	// Reference-frame pixels along the face's outline below the brows that the
	// texture takes from just inside instead (see face_avatar.cpp).
	int rimPixels = 3;
};

class FaceAvatar
{
public:
	// Binds `mesh` to `model` and sets up its deformer and renderer on
	// `context` (borrowed: it must outlive the avatar). `source` names the mesh
	// in errors (a file, or "the default avatar"): a correspondence for another
	// landmark count, an ill-conditioned RBF system, a mesh the renderer refuses.
	static Result<std::unique_ptr<FaceAvatar>> create(EglContext &context,
	                                                  const FaceModel &model, AvatarMesh mesh,
	                                                  const std::string &source,
	                                                  const FaceAvatarOptions &options = {});

	// The project's default avatar for `model`: generateAvatar() on its mean
	// shape, the head's skin coloured like the mean appearance at the face's rim
	// so that the seam between texture and material is not a change of colour.
	static Result<AvatarMesh> defaultMesh(const FaceModel &model,
	                                      const AvatarOptions &options = {});

	// One frame: b_s (pose-free) deforms the mesh, `shapeNormalised` (the model's
	// reference frame, CV_8UC3) textures its face, `pose` places it. `out` is
	// reused; nothing is allocated per frame.
	Status render(const Eigen::VectorXd &bs, const cv::Mat &shapeNormalised,
	              const glm::mat4 &pose, cv::Mat &out);

	// The avatar's pose for a tracked face: its similarity relative to the
	// model's mean pose (Section 5.1: live retargeting).
	glm::mat4 trackedPose(const SimilarityTransform &pose) const;

	const AvatarMesh &mesh() const { return mesh_; }
	const AvatarBinding &binding() const { return binding_; }
	const RbfDeformer &deformer() const { return deformer_; }
	const AvatarRenderer &glRenderer() const { return *renderer_; }
	// The deformed positions of the last frame (3 x vertices).
	const std::vector<float> &positions() const { return positions_; }

private:
	explicit FaceAvatar(const FaceModel &model) : model_(model) {}

	const FaceModel &model_;
	AvatarMesh mesh_;
	AvatarBinding binding_;
	RbfDeformer deformer_;
	std::unique_ptr<AvatarRenderer> renderer_;
	SimilarityTransform modelToReference_;
	ShapeVector shape_;     // model frame
	ShapeVector reference_; // reference-frame pixels
	std::vector<float> displacements_;
	std::vector<float> positions_;
};

} // namespace th
