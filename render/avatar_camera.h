#pragma once

// The geometry of looking at the avatar, apart from OpenGL: the camera that
// frames the mesh at rest, the poses that turn it (Section 5.1), and where a
// mesh point lands in the picture.
//
// The camera looks down -z at the centre of the rest bounding box (or of the
// face's, for a close-up) and stands back far enough to fit the box's front in
// the frame with a margin. The projection is upside down (a flip in y) so that
// glReadPixels delivers the picture's rows top first, with no flip pass.

#include <glm/glm.hpp>

#include "render/avatar_mesh.h"
#include "tracking/similarity_transform.h"

namespace th {

struct CameraFraming {
	glm::vec3 centre{ 0.0f }; // of the whole rest bounding box: poses turn about it
	glm::mat4 view{ 1.0f };
	glm::mat4 projection{ 1.0f };

	// Mesh space -> view space under `pose`, applied about `centre`.
	glm::mat4 model(const glm::mat4 &pose) const;
	// Where a mesh point (before pose) lands in a width x height picture:
	// pixels, x right, y down (pixel centres at integers), z the depth in [0, 1].
	glm::vec3 project(const glm::vec3 &meshPoint, const glm::mat4 &pose, int width,
	                  int height) const;
};

// `framing`: the box's front fits the picture with this margin (1: it touches
// the edges in its tighter direction). `closeUp`: frame the face vertices' box
// (ignored for a mesh without face vertices).
CameraFraming frameCamera(const AvatarMesh &mesh, int width, int height, float fovYDegrees,
                          float framing, bool closeUp);

// A head pose: yaw about y (positive turns the face towards +x, the viewer's
// right), pitch about x (positive looks down), roll about z (positive turns
// counter-clockwise as the viewer sees it), applied in the order roll, pitch,
// yaw; then the translation (mesh units).
glm::mat4 poseMatrix(double yawDeg, double pitchDeg, double rollDeg, glm::vec3 translation);

// The pose for live retargeting from the tracker's 2D similarity (Section 5.1):
// the in-plane rotation relative to `mean` is the roll, the scale relative to
// it a uniform scale, and the shift of the face (image pixels, y down) times
// `meshUnitsPerPixel` the translation (y up). At the mean pose: identity.
glm::mat4 poseFromSimilarity(const SimilarityTransform &pose, const SimilarityTransform &mean,
                             double meshUnitsPerPixel);

} // namespace th
