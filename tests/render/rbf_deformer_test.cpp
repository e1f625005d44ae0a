// Eqs. (4)-(5): the RBF deformation of the avatar's face.

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mesh_fixture.h"
#include "render/avatar_binding.h"
#include "render/avatar_generator.h"
#include "render/rbf_deformer.h"

namespace th {
namespace {

struct Rig {
	cv::Size size;
	ShapeVector mean;
	AvatarMesh mesh;
	AvatarBinding binding;
	RbfDeformer deformer;
};

// A small generated avatar (1500 face vertices) on the fixture's mean shape.
const Rig &rig()
{
	static const Rig r = [] {
		Rig rig;
		rig.mean = test::fixtureMeanShape(rig.size);
		AvatarOptions options;
		options.faceVertices = 1500;
		Result<AvatarMesh> mesh = generateAvatar(rig.mean, rig.size, "ibug68", options);
		EXPECT_TRUE(mesh) << mesh.error().message();
		rig.mesh = std::move(*mesh);
		Result<AvatarBinding> b =
		        AvatarBinding::create(rig.mesh, rig.mean, rig.size, "gen");
		EXPECT_TRUE(b) << b.error().message();
		rig.binding = std::move(*b);
		Result<RbfDeformer> d = RbfDeformer::create(rig.mesh, rig.binding);
		EXPECT_TRUE(d) << d.error().message();
		rig.deformer = std::move(*d);
		return rig;
	}();
	return r;
}

// The mouth opening: the jaw drops (most at the chin), the lower lip with it, the
// corners a little; reference pixels, y down.
ShapeVector mouthOpen(const ShapeVector &mean, double px)
{
	ShapeVector s = mean;
	const auto down = [&](int i, double d) { s[2 * i + 1] += d; };
	for (int i = 4; i <= 12; ++i)
		down(i, px * (1 - std::abs(i - 8) / 5.0));
	for (int i : { 55, 56, 57, 58, 59, 65, 66, 67 })
		down(i, px * 0.9);
	down(48, 0.3 * px);
	down(54, 0.3 * px);
	s[2 * 48] += 0.2 * px; // and the corners come in
	s[2 * 54] -= 0.2 * px;
	return s;
}

std::vector<float> deformed(const Rig &r, const std::vector<float> &u)
{
	std::vector<float> out(3 * r.mesh.numVertices());
	r.deformer.deform(u.data(), out.data());
	return out;
}

glm::vec3 at(const std::vector<float> &p, size_t v)
{
	return { p[3 * v], p[3 * v + 1], p[3 * v + 2] };
}

TEST(RbfDeformer, DefaultSigmaIsThePapers64Pixels)
{
	const Rig &r = rig();
	EXPECT_NEAR(r.deformer.sigma(), 64 * r.binding.meshUnitsPerPixel(), 1e-12);
	EXPECT_EQ(r.deformer.numConstrained(), 68);
	size_t faceCount = 0;
	for (uint8_t f : r.mesh.face)
		faceCount += f;
	EXPECT_EQ(r.deformer.interpolatedVertices().size(), faceCount - 68);
	Result<RbfDeformer> d = RbfDeformer::create(r.mesh, r.binding, RbfOptions{ 0.02, 1e-6 });
	ASSERT_TRUE(d);
	EXPECT_EQ(d->sigma(), 0.02);
}

TEST(RbfDeformer, ZeroDisplacementIsTheRestPose)
{
	const Rig &r = rig();
	const std::vector<float> p = deformed(r, std::vector<float>(3 * 68, 0.0f));
	for (size_t v = 0; v < r.mesh.numVertices(); ++v)
		ASSERT_EQ(at(p, v), r.mesh.positions[v]) << v;
}

TEST(RbfDeformer, ConstrainedVerticesLandOnTheirLandmarks)
{
	// Eq. (4) to 1e-4 mesh units, and the landmark positions themselves: each
	// constrained vertex's (x, y) is the moved landmark mapped into the mesh.
	const Rig &r = rig();
	const ShapeVector shape = mouthOpen(r.mean, 12);
	std::vector<float> u(3 * 68);
	r.binding.displacements(shape, u.data());
	const std::vector<float> p = deformed(r, u);
	for (int i = 0; i < 68; ++i) {
		const size_t v = static_cast<size_t>(r.mesh.landmarkVertex[static_cast<size_t>(i)]);
		const glm::vec3 want =
		        r.mesh.positions[v] + glm::vec3(u[3 * i], u[3 * i + 1], u[3 * i + 2]);
		EXPECT_LT(glm::distance(at(p, v), want), 1e-4f) << i;
		const glm::dvec2 m = r.binding.toMesh({ shape[2 * i], shape[2 * i + 1] });
		EXPECT_NEAR(p[3 * v], m.x, 1e-4) << i;
		EXPECT_NEAR(p[3 * v + 1], m.y, 1e-4) << i;
	}
}

TEST(RbfDeformer, NonFaceVerticesNeverMove)
{
	const Rig &r = rig();
	std::vector<float> u(3 * 68);
	r.binding.displacements(mouthOpen(r.mean, 15), u.data());
	const std::vector<float> p = deformed(r, u);
	size_t moved = 0;
	for (size_t v = 0; v < r.mesh.numVertices(); ++v) {
		if (!r.mesh.face[v])
			ASSERT_EQ(at(p, v), r.mesh.positions[v]) << v;
		else if (at(p, v) != r.mesh.positions[v])
			++moved;
	}
	EXPECT_GT(moved, 500u); // and the face does move
}

// Smoothness, precisely: no interpolated vertex moves further than the largest
// displacement among its 8 nearest constrained vertices (rest distance in 3D)
// plus 12% of the largest displacement anywhere. The slack is there because
// phi's tails reach every vertex (sigma is 64 px, about 40% of the face's width):
// measured, the worst excess is 10%, on the lower lip, which the chin (moving
// more than the lips, and not among the 8 nearest) pulls a little further.
TEST(RbfDeformer, UnconstrainedVerticesMoveNoFurtherThanTheirNeighboursAllow)
{
	const Rig &r = rig();
	std::vector<float> u(3 * 68);
	r.binding.displacements(mouthOpen(r.mean, 15), u.data());
	const std::vector<float> p = deformed(r, u);
	std::vector<std::pair<float, int>> near(68);
	float largest = 0;
	for (int j = 0; j < 68; ++j)
		largest = std::max(largest,
		                   glm::length(glm::vec3(u[3 * j], u[3 * j + 1], u[3 * j + 2])));
	float worstRatio = 0;
	for (uint32_t v : r.deformer.interpolatedVertices()) {
		for (int j = 0; j < 68; ++j) {
			const size_t c =
			        static_cast<size_t>(r.mesh.landmarkVertex[static_cast<size_t>(j)]);
			near[static_cast<size_t>(j)] = {
				glm::distance(r.mesh.positions[v], r.mesh.positions[c]), j
			};
		}
		std::partial_sort(near.begin(), near.begin() + 8, near.end());
		float allowed = 0;
		for (int k = 0; k < 8; ++k) {
			const int j = near[static_cast<size_t>(k)].second;
			allowed = std::max(allowed, glm::length(glm::vec3(u[3 * j], u[3 * j + 1],
			                                                  u[3 * j + 2])));
		}
		const float d = glm::distance(at(p, v), r.mesh.positions[v]);
		ASSERT_LE(d, allowed + 0.12f * largest) << "vertex " << v;
		if (allowed > 0)
			worstRatio = std::max(worstRatio, d / allowed);
	}
	RecordProperty("worst_ratio", std::to_string(worstRatio));
}

// And locally: no face edge stretches or shears more, relative to its length,
// than the most any two landmarks move relative to their distance.
TEST(RbfDeformer, NoFaceEdgeDeformsMoreThanTheLandmarksDo)
{
	const Rig &r = rig();
	std::vector<float> u(3 * 68);
	r.binding.displacements(mouthOpen(r.mean, 15), u.data());
	const std::vector<float> p = deformed(r, u);
	const auto disp = [&](size_t v) { return at(p, v) - r.mesh.positions[v]; };
	float landmarks = 0;
	for (size_t i = 0; i < 68; ++i)
		for (size_t j = 0; j < i; ++j) {
			const size_t a = static_cast<size_t>(r.mesh.landmarkVertex[i]);
			const size_t b = static_cast<size_t>(r.mesh.landmarkVertex[j]);
			landmarks = std::max(landmarks, glm::distance(disp(a), disp(b)) /
			                                        glm::distance(r.mesh.positions[a],
			                                                      r.mesh.positions[b]));
		}
	float edges = 0;
	for (size_t t = 0; t < r.mesh.indices.size(); t += 3)
		for (size_t k = 0; k < 3; ++k) {
			const size_t a = r.mesh.indices[t + k], b = r.mesh.indices[t + (k + 1) % 3];
			if (r.mesh.face[a] && r.mesh.face[b])
				edges = std::max(edges, glm::distance(disp(a), disp(b)) /
				                                glm::distance(r.mesh.positions[a],
				                                              r.mesh.positions[b]));
		}
	EXPECT_GT(landmarks, 0.5f);
	EXPECT_LE(edges, 1.05f * landmarks);
}

TEST(RbfDeformer, AConstantDisplacementMovesTheFaceNearlyRigidly)
{
	// All landmarks move by c: every interpolated face vertex follows by nearly c. An
	// exp(-r/sigma) interpolant is not exact for constants, so "nearly" is within 5%
	// (measured: 2.9% at worst).
	const Rig &r = rig();
	const glm::vec3 c(0.004f, -0.002f, 0.0f);
	std::vector<float> u(3 * 68);
	for (int i = 0; i < 68; ++i) {
		u[3 * i] = c.x;
		u[3 * i + 1] = c.y;
		u[3 * i + 2] = c.z;
	}
	const std::vector<float> p = deformed(r, u);
	float worst = 0;
	for (uint32_t v : r.deformer.interpolatedVertices()) {
		const glm::vec3 d = at(p, v) - r.mesh.positions[v];
		worst = std::max(worst, glm::distance(d, c) / glm::length(c));
	}
	EXPECT_LT(worst, 0.05f);
	RecordProperty("worst_relative_deviation", std::to_string(worst));
}

TEST(RbfDeformer, DeformationIsLinearInTheDisplacements)
{
	const Rig &r = rig();
	std::vector<float> u1(3 * 68), u2(3 * 68), u12(3 * 68);
	r.binding.displacements(mouthOpen(r.mean, 10), u1.data());
	for (int i = 0; i < 3 * 68; ++i) {
		u2[static_cast<size_t>(i)] = 0.001f * std::sin(0.7f * static_cast<float>(i));
		u12[static_cast<size_t>(i)] =
		        u1[static_cast<size_t>(i)] + u2[static_cast<size_t>(i)];
	}
	const std::vector<float> p1 = deformed(r, u1), p2 = deformed(r, u2), p12 = deformed(r, u12);
	for (size_t v = 0; v < r.mesh.numVertices(); ++v) {
		const glm::vec3 sum = at(p1, v) + at(p2, v) - r.mesh.positions[v];
		ASSERT_LT(glm::distance(at(p12, v), sum), 1e-6f) << v;
	}
}

TEST(RbfDeformer, RejectsBadOptions)
{
	const Rig &r = rig();
	EXPECT_FALSE(RbfDeformer::create(r.mesh, 0.0));
	EXPECT_FALSE(RbfDeformer::create(r.mesh, 1e-3, RbfOptions{ 0.0, -1.0 }));
	AvatarMesh broken = r.mesh;
	broken.landmarkVertex.push_back(static_cast<int32_t>(broken.numVertices()));
	EXPECT_FALSE(RbfDeformer::create(broken, 1e-3));
}

} // namespace
} // namespace th
