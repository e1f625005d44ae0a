#pragma once

// Binds an avatar mesh to a face model's reference frame (Section 5.1): the 2D
// similarity from the reference frame (the mean shape laid out in pixels, y down)
// to the constrained vertices' rest (x, y) in mesh units (y up), fitted by least
// squares. From it come the face texture coordinates (the shape-normalised image
// is the reference frame, so a face vertex samples it where its rest position
// maps to: the texture follows the mesh as it deforms) and Eq. (4)'s
// displacements of the constrained vertices for a shape.

#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <opencv2/core.hpp>

#include "platform/error.h"
#include "render/avatar_mesh.h"
#include "tracking/similarity_transform.h"

namespace th {

class AvatarBinding
{
public:
	AvatarBinding() = default;

	// `referenceMean` is the model's mean shape in reference-frame pixels
	// (FaceModel::warp().reference(), 2N) and `referenceSize` the frame's size
	// (warp().mask().size()); `source` names the avatar in error messages. The
	// mesh's landmark count must be N.
	static Result<AvatarBinding> create(const AvatarMesh &mesh,
	                                    const ShapeVector &referenceMean,
	                                    cv::Size referenceSize, const std::string &source);

	int numPoints() const { return static_cast<int>(mean_.size() / 2); }
	cv::Size referenceSize() const { return size_; }
	const ShapeVector &referenceMean() const { return mean_; }

	// Mesh units per reference pixel (the similarity's scale).
	double meshUnitsPerPixel() const { return toMesh_.scale(); }
	// RMS distance (mesh units) between the constrained vertices' rest (x, y) and
	// the mean shape mapped into the mesh: 0 for a mesh made for this model.
	double fitResidual() const { return residual_; }

	// Reference pixel (x right, y down) <-> mesh (x, y) (y up).
	glm::dvec2 toMesh(glm::dvec2 reference) const;
	glm::dvec2 toReference(glm::dvec2 mesh) const;

	// Texture coordinates of every vertex: the rest (x, y) mapped into the
	// reference frame, (x + 0.5, y + 0.5) / size, so (0, 0) is the top left
	// corner of the reference image's first row as it is uploaded (row 0 first)
	// and texel centres fall on pixel centres. Only the face vertices' are meant
	// for sampling; the others are the same projection, for a renderer that wants
	// one attribute array for the whole mesh.
	const std::vector<glm::vec2> &texCoords() const { return texCoords_; }

	// Eq. (4): u_i = p_i - p_i^(0) for the N constrained vertices, from `shape` (2N,
	// a pose-free shape in reference-frame pixels, such as a shape-model instance
	// mapped into the reference frame): the landmark's displacement from the mean
	// through the similarity's linear part, z = 0. Writes N x 3 floats to `out`;
	// allocates nothing.
	void displacements(const ShapeVector &shape, float *out) const;
	void displacements(const double *shape, float *out) const;

private:
	ShapeVector mean_;
	cv::Size size_;
	// Acts on (x, -y) of a reference pixel: the frame's y axis points down, the
	// mesh's up, and a similarity alone cannot reflect.
	SimilarityTransform toMesh_;
	SimilarityTransform toFlippedReference_;
	double residual_ = 0;
	std::vector<glm::vec2> texCoords_;
};

} // namespace th
