#include "render/avatar_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>

namespace th {

glm::mat4 CameraFraming::model(const glm::mat4 &pose) const
{
	// Section 5.1: pose is applied to the mesh before rendering, about its centre.
	return view * glm::translate(glm::mat4(1.0f), centre) * pose *
	       glm::translate(glm::mat4(1.0f), -centre);
}

glm::vec3 CameraFraming::project(const glm::vec3 &meshPoint, const glm::mat4 &pose, int width,
                                 int height) const
{
	const glm::vec4 clip = projection * model(pose) * glm::vec4(meshPoint, 1.0f);
	const glm::vec3 ndc = glm::vec3(clip) / clip.w;
	// The projection's flip makes row 0 the top one, as read back.
	return { (ndc.x * 0.5f + 0.5f) * static_cast<float>(width) - 0.5f,
		 (ndc.y * 0.5f + 0.5f) * static_cast<float>(height) - 0.5f, ndc.z * 0.5f + 0.5f };
}

CameraFraming frameCamera(const AvatarMesh &mesh, int width, int height, float fovYDegrees,
                          float framing, bool closeUp)
{
	auto box = [&](bool faceOnly, glm::vec3 &lo, glm::vec3 &hi) {
		lo = glm::vec3(std::numeric_limits<float>::max());
		hi = glm::vec3(-std::numeric_limits<float>::max());
		for (size_t v = 0; v < mesh.positions.size(); ++v)
			if (!faceOnly || mesh.face[v]) {
				lo = glm::min(lo, mesh.positions[v]);
				hi = glm::max(hi, mesh.positions[v]);
			}
	};
	CameraFraming c;
	glm::vec3 lo, hi;
	box(false, lo, hi);
	c.centre = 0.5f * (lo + hi);
	const float radius = glm::length(0.5f * (hi - lo));
	if (closeUp && std::find(mesh.face.begin(), mesh.face.end(), 1) != mesh.face.end())
		box(true, lo, hi);
	const glm::vec3 target = 0.5f * (lo + hi);
	const glm::vec3 half = glm::max(0.5f * (hi - lo), glm::vec3(1e-6f));
	const float aspect = static_cast<float>(width) / static_cast<float>(height);
	const float tanHalf = std::tan(glm::radians(fovYDegrees) * 0.5f);
	const float toFront = framing * std::max(half.y / tanHalf, half.x / (tanHalf * aspect));
	const float distance = toFront + half.z;
	c.view = glm::lookAt(target + glm::vec3(0.0f, 0.0f, distance), target,
	                     glm::vec3(0.0f, 1.0f, 0.0f));
	// Depth range: the whole mesh, turned any way about its centre.
	const float toCentre = glm::length(target + glm::vec3(0.0f, 0.0f, distance) - c.centre);
	const float nearPlane = std::max(0.01f * toCentre, toCentre - 2.0f * radius);
	const float farPlane = toCentre + 4.0f * radius;
	// Upside down, so that glReadPixels's bottom-up rows come out top first.
	c.projection = glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, -1.0f, 1.0f)) *
	               glm::perspective(glm::radians(fovYDegrees), aspect, nearPlane, farPlane);
	return c;
}

glm::mat4 poseMatrix(double yawDeg, double pitchDeg, double rollDeg, glm::vec3 translation)
{
	const glm::mat4 yaw = glm::rotate(glm::mat4(1.0f), glm::radians(static_cast<float>(yawDeg)),
	                                  glm::vec3(0.0f, 1.0f, 0.0f));
	const glm::mat4 pitch =
	        glm::rotate(glm::mat4(1.0f), glm::radians(static_cast<float>(pitchDeg)),
	                    glm::vec3(1.0f, 0.0f, 0.0f));
	const glm::mat4 roll =
	        glm::rotate(glm::mat4(1.0f), glm::radians(static_cast<float>(rollDeg)),
	                    glm::vec3(0.0f, 0.0f, 1.0f));
	return glm::translate(glm::mat4(1.0f), translation) * yaw * pitch * roll;
}

glm::mat4 poseFromSimilarity(const SimilarityTransform &pose, const SimilarityTransform &mean,
                             double meshUnitsPerPixel)
{
	const double meanScale = mean.scale();
	const double scale = meanScale > 0 ? pose.scale() / meanScale : 1.0;
	// Image angles turn clockwise on screen (y down); the mesh's roll is
	// counter-clockwise as seen, hence the sign.
	const double roll = -(pose.angle() - mean.angle());
	const glm::vec3 shift(static_cast<float>((pose.tx - mean.tx) * meshUnitsPerPixel),
	                      static_cast<float>(-(pose.ty - mean.ty) * meshUnitsPerPixel), 0.0f);
	return glm::translate(glm::mat4(1.0f), shift) *
	       glm::rotate(glm::mat4(1.0f), static_cast<float>(roll), glm::vec3(0.0f, 0.0f, 1.0f)) *
	       glm::scale(glm::mat4(1.0f), glm::vec3(static_cast<float>(scale)));
}

} // namespace th
