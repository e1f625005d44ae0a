#include "render/avatar_binding.h"

#include <cmath>

namespace th {

Result<AvatarBinding> AvatarBinding::create(const AvatarMesh &mesh,
                                            const ShapeVector &referenceMean,
                                            cv::Size referenceSize, const std::string &source)
{
	if (Status s = mesh.validate(source); !s)
		return s.error();
	const Eigen::Index n = referenceMean.size() / 2;
	if (referenceMean.size() % 2 != 0 || n < 2)
		return Error{ ErrorCode::InvalidArgument,
			      source + ": the model's mean shape has " +
			              std::to_string(referenceMean.size()) +
			              " values, not 2N with N >= 2" };
	if (static_cast<size_t>(n) != mesh.landmarkVertex.size())
		return Error{ ErrorCode::InvalidArgument,
			      "the avatar " + source + " has " +
			              std::to_string(mesh.landmarkVertex.size()) +
			              " landmark vertices but the model has " + std::to_string(n) +
			              " points" };
	if (referenceSize.width <= 0 || referenceSize.height <= 0)
		return Error{ ErrorCode::InvalidArgument,
			      source + ": the model's reference frame is empty" };
	if (!referenceMean.allFinite())
		return Error{ ErrorCode::InvalidArgument,
			      source + ": the model's mean shape is not finite" };

	// Flip the reference frame's y so that a similarity can map it onto the mesh.
	ShapeVector flipped(2 * n), rest(2 * n);
	for (Eigen::Index i = 0; i < n; ++i) {
		flipped[2 * i] = referenceMean[2 * i];
		flipped[2 * i + 1] = -referenceMean[2 * i + 1];
		const glm::vec3 &p = mesh.positions[static_cast<size_t>(
		        mesh.landmarkVertex[static_cast<size_t>(i)])];
		rest[2 * i] = p.x;
		rest[2 * i + 1] = p.y;
	}
	AvatarBinding b;
	b.toMesh_ = alignSimilarity(flipped, rest);
	const double scale = b.toMesh_.scale();
	if (!std::isfinite(scale) || scale < 1e-12)
		return Error{ ErrorCode::InvalidArgument,
			      source + ": the landmark vertices and the model's mean shape do not "
			               "span a similarity (coincident points?)" };
	b.toFlippedReference_ = b.toMesh_.inverse();
	b.mean_ = referenceMean;
	b.size_ = referenceSize;

	const ShapeVector mapped = b.toMesh_.apply(flipped);
	b.residual_ = std::sqrt((mapped - rest).squaredNorm() / static_cast<double>(n));

	b.texCoords_.resize(mesh.numVertices());
	for (size_t v = 0; v < mesh.numVertices(); ++v) {
		const glm::dvec2 r = b.toReference({ mesh.positions[v].x, mesh.positions[v].y });
		b.texCoords_[v] = glm::vec2((r.x + 0.5) / referenceSize.width,
		                            (r.y + 0.5) / referenceSize.height);
	}
	return b;
}

glm::dvec2 AvatarBinding::toMesh(glm::dvec2 reference) const
{
	const double in[2] = { reference.x, -reference.y };
	double out[2];
	toMesh_.apply(in, out, 1);
	return { out[0], out[1] };
}

glm::dvec2 AvatarBinding::toReference(glm::dvec2 mesh) const
{
	const double in[2] = { mesh.x, mesh.y };
	double out[2];
	toFlippedReference_.apply(in, out, 1);
	return { out[0], -out[1] };
}

void AvatarBinding::displacements(const ShapeVector &shape, float *out) const
{
	assert(shape.size() == mean_.size());
	displacements(shape.data(), out);
}

void AvatarBinding::displacements(const double *shape, float *out) const
{
	// Eq. (4) through the linear part [c -s; s c] of the similarity, applied to the
	// y-flipped displacement in the reference frame.
	const double c = 1 + toMesh_.a, s = toMesh_.b;
	const int n = numPoints();
	for (int i = 0; i < n; ++i) {
		const double dx = shape[2 * i] - mean_[2 * i];
		const double dy = -(shape[2 * i + 1] - mean_[2 * i + 1]);
		out[3 * i] = static_cast<float>(c * dx - s * dy);
		out[3 * i + 1] = static_cast<float>(s * dx + c * dy);
		out[3 * i + 2] = 0.0f;
	}
}

} // namespace th
