// The default avatar: a valid, closed, oriented mesh whose face is dense, joined
// to the head without a gap, with plausible depth and colours.

#include <algorithm>
#include <map>
#include <queue>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "mesh_fixture.h"
#include "render/avatar_binding.h"
#include "render/avatar_generator.h"

namespace th {
namespace {

struct Generated {
	cv::Size size;
	ShapeVector mean;
	AvatarMesh mesh;
};

const Generated &generated()
{
	static const Generated g = [] {
		Generated out;
		out.mean = test::fixtureMeanShape(out.size);
		Result<AvatarMesh> mesh = generateAvatar(out.mean, out.size, "ibug68");
		EXPECT_TRUE(mesh) << mesh.error().message();
		out.mesh = std::move(*mesh);
		return out;
	}();
	return g;
}

using Edge = std::pair<uint32_t, uint32_t>;

// Directed edge -> number of triangles traversing it that way.
std::map<Edge, int> directedEdges(const AvatarMesh &m)
{
	std::map<Edge, int> e;
	for (size_t t = 0; t < m.indices.size(); t += 3)
		for (size_t k = 0; k < 3; ++k)
			++e[{ m.indices[t + k], m.indices[t + (k + 1) % 3] }];
	return e;
}

// The vertices reachable from `start` along triangle edges.
std::vector<uint8_t> component(const AvatarMesh &m, uint32_t start)
{
	std::vector<std::vector<uint32_t>> adj(m.numVertices());
	for (size_t t = 0; t < m.indices.size(); t += 3)
		for (size_t k = 0; k < 3; ++k) {
			adj[m.indices[t + k]].push_back(m.indices[t + (k + 1) % 3]);
			adj[m.indices[t + (k + 1) % 3]].push_back(m.indices[t + k]);
		}
	std::vector<uint8_t> seen(m.numVertices(), 0);
	std::queue<uint32_t> q;
	q.push(start);
	seen[start] = 1;
	while (!q.empty()) {
		const uint32_t v = q.front();
		q.pop();
		for (uint32_t w : adj[v])
			if (!seen[w]) {
				seen[w] = 1;
				q.push(w);
			}
	}
	return seen;
}

TEST(AvatarGenerator, IsAValidDenseMeshOfTheRightSize)
{
	const AvatarMesh &m = generated().mesh;
	ASSERT_TRUE(m.validate("generated"));
	size_t face = 0;
	for (uint8_t f : m.face)
		face += f;
	EXPECT_GT(face, 3500u); // default: about 5000
	EXPECT_LT(face, 6500u);
	EXPECT_GT(m.numVertices(), face + 2000); // a head and a bust besides
	EXPECT_LT(m.numVertices(), 15000u);
	EXPECT_EQ(m.landmarkVertex.size(), 68u);
	EXPECT_EQ(m.pointScheme, "ibug68");
	ASSERT_EQ(m.normals.size(), m.numVertices());
	ASSERT_EQ(m.colours.size(), m.numVertices());
	for (const glm::vec3 &n : m.normals)
		ASSERT_NEAR(glm::length(n), 1.0f, 1e-4f);
}

TEST(AvatarGenerator, FollowsTheMeanShapeThroughASimilarity)
{
	const Generated &g = generated();
	Result<AvatarBinding> b = AvatarBinding::create(g.mesh, g.mean, g.size, "generated");
	ASSERT_TRUE(b) << b.error().message();
	EXPECT_LT(b->fitResidual(), 1e-6);
	double minX = 1e9, maxX = -1e9;
	for (int i = 0; i < 68; ++i) {
		minX = std::min(minX, g.mean[2 * i]);
		maxX = std::max(maxX, g.mean[2 * i]);
	}
	EXPECT_NEAR(b->meshUnitsPerPixel(), AvatarOptions{}.faceWidth / (maxX - minX), 1e-9);
	// Face vertices sample the reference frame inside it.
	for (size_t v = 0; v < g.mesh.numVertices(); ++v)
		if (g.mesh.face[v]) {
			ASSERT_GE(b->texCoords()[v].x, 0.0f);
			ASSERT_LE(b->texCoords()[v].x, 1.0f);
			ASSERT_GE(b->texCoords()[v].y, 0.0f);
			ASSERT_LE(b->texCoords()[v].y, 1.0f);
		}
}

TEST(AvatarGenerator, FaceIsJoinedToTheHeadWithoutTears)
{
	const AvatarMesh &m = generated().mesh;
	const std::map<Edge, int> edges = directedEdges(m);
	// Consistently oriented: no directed edge twice.
	for (const auto &[e, count] : edges)
		ASSERT_EQ(count, 1) << e.first << "-" << e.second;
	// Every edge touching the face, the face/non-face seam included, has a
	// triangle on each side: nothing can open when the face moves.
	size_t seam = 0;
	for (const auto &[e, count] : edges) {
		if (!m.face[e.first] && !m.face[e.second])
			continue;
		ASSERT_TRUE(edges.count({ e.second, e.first }))
		        << "edge " << e.first << "-" << e.second << " has one triangle";
		seam += m.face[e.first] != m.face[e.second];
	}
	EXPECT_GT(seam, 100u);
	// Face, forehead, the back of the head: one closed surface.
	const std::vector<uint8_t> head = component(m, 0);
	size_t headVertices = 0;
	for (size_t v = 0; v < m.numVertices(); ++v) {
		if (m.face[v]) {
			ASSERT_TRUE(head[v]) << "face vertex " << v << " off the head";
		}
		headVertices += head[v];
	}
	for (const auto &[e, count] : edges) {
		if (head[e.first]) {
			ASSERT_TRUE(edges.count({ e.second, e.first }))
			        << "the head is open at " << e.first << "-" << e.second;
		}
	}
	EXPECT_GT(headVertices, m.numVertices() / 2);
	// Its triangles face outwards: the signed volume is positive.
	double volume = 0;
	for (size_t t = 0; t < m.indices.size(); t += 3)
		if (head[m.indices[t]]) {
			const glm::dvec3 a(m.positions[m.indices[t]]),
			        b(m.positions[m.indices[t + 1]]), c(m.positions[m.indices[t + 2]]);
			volume += glm::dot(a, glm::cross(b, c)) / 6;
		}
	const double F = AvatarOptions{}.faceWidth;
	EXPECT_GT(volume, 0.5 * F * F * F); // a head of 1.1 x 1.6 x 1.3 face widths
}

TEST(AvatarGenerator, CoversTheInsideOfTheMouth)
{
	// The inner-lip polygon (60-67) of the mean shape is face: some face vertex
	// lies strictly inside it, and its centre is inside a face triangle.
	const AvatarMesh &m = generated().mesh;
	std::vector<cv::Point2f> lips;
	for (int i = 60; i < 68; ++i) {
		const glm::vec3 &p =
		        m.positions[static_cast<size_t>(m.landmarkVertex[static_cast<size_t>(i)])];
		lips.emplace_back(p.x, p.y);
	}
	cv::Point2f centre(0, 0);
	for (const cv::Point2f &p : lips)
		centre += p * (1.0f / 8);
	bool covered = false;
	for (size_t t = 0; t < m.indices.size() && !covered; t += 3) {
		const uint32_t a = m.indices[t], b = m.indices[t + 1], c = m.indices[t + 2];
		if (!m.face[a] || !m.face[b] || !m.face[c])
			continue;
		const std::vector<cv::Point2f> tri = { { m.positions[a].x, m.positions[a].y },
			                               { m.positions[b].x, m.positions[b].y },
			                               { m.positions[c].x, m.positions[c].y } };
		covered = cv::pointPolygonTest(tri, centre, false) >= 0;
	}
	EXPECT_TRUE(covered);
}

TEST(AvatarGenerator, HasPlausibleDepth)
{
	const AvatarMesh &m = generated().mesh;
	const auto z = [&](int landmark) {
		return m.positions[static_cast<size_t>(
		                           m.landmarkVertex[static_cast<size_t>(landmark)])]
		        .z;
	};
	const float F = static_cast<float>(AvatarOptions{}.faceWidth);
	// The nose tip stands well in front of the eye corners, the mouth and the jaw.
	for (int eye : { 36, 39, 42, 45 })
		EXPECT_GT(z(30), z(eye) + 0.1f * F) << eye;
	EXPECT_GT(z(30), z(51) + 0.05f * F);
	EXPECT_GT(z(30), z(0) + 0.2f * F);
	// Lips in front of the mouth corners; the jaw's ends far behind the chin.
	EXPECT_GT(z(51), z(48));
	EXPECT_GT(z(8), z(0) + 0.1f * F);
	// The bridge between the eyes stands above the inner eye corners.
	EXPECT_GT(z(27), z(39));
	// The face is in front of the ear plane, the back of the head behind it.
	float minZ = 1e9f, maxZ = -1e9f;
	for (const glm::vec3 &p : m.positions) {
		minZ = std::min(minZ, p.z);
		maxZ = std::max(maxZ, p.z);
	}
	EXPECT_EQ(maxZ, z(30));
	EXPECT_LT(minZ, -0.5f * F);
	for (size_t v = 0; v < m.numVertices(); ++v) {
		if (m.face[v]) {
			ASSERT_GT(m.positions[v].z, 0.0f) << v;
		}
	}
}

TEST(AvatarGenerator, ColoursHairSkinAndShirt)
{
	const AvatarMesh &m = generated().mesh;
	const AvatarOptions o;
	size_t top = 0, bottom = 0, nose = static_cast<size_t>(m.landmarkVertex[30]);
	for (size_t v = 0; v < m.numVertices(); ++v) {
		if (m.positions[v].y > m.positions[top].y)
			top = v;
		if (m.positions[v].y < m.positions[bottom].y)
			bottom = v;
	}
	EXPECT_EQ(m.colours[top], glm::vec4(o.hairRgb[0], o.hairRgb[1], o.hairRgb[2], 1));
	EXPECT_EQ(m.colours[bottom], glm::vec4(o.shirtRgb[0], o.shirtRgb[1], o.shirtRgb[2], 1));
	EXPECT_EQ(m.colours[nose], glm::vec4(o.skinRgb[0], o.skinRgb[1], o.skinRgb[2], 1));
}

TEST(AvatarGenerator, IsDeterministicAndFollowsItsOptions)
{
	const Generated &g = generated();
	AvatarOptions o;
	o.faceVertices = 800;
	o.faceWidth = 14; // centimetres
	o.skinRgb = { 0.9f, 0.7f, 0.6f };
	Result<AvatarMesh> a = generateAvatar(g.mean, g.size, "ibug68", o);
	Result<AvatarMesh> b = generateAvatar(g.mean, g.size, "ibug68", o);
	ASSERT_TRUE(a && b);
	EXPECT_EQ(a->positions, b->positions);
	EXPECT_EQ(a->indices, b->indices);
	size_t face = 0;
	float minX = 1e9f, maxX = -1e9f;
	for (size_t v = 0; v < a->numVertices(); ++v) {
		face += a->face[v];
		if (a->face[v]) {
			minX = std::min(minX, a->positions[v].x);
			maxX = std::max(maxX, a->positions[v].x);
		}
	}
	EXPECT_GT(face, 550u);
	EXPECT_LT(face, 1100u);
	EXPECT_NEAR(maxX - minX, 14.0f, 1e-3f);
	EXPECT_EQ(a->colours[static_cast<size_t>(a->landmarkVertex[30])],
	          glm::vec4(0.9f, 0.7f, 0.6f, 1));
}

TEST(AvatarGenerator, HandlesAnUnknownScheme)
{
	// 22 of the 68 points (jaw, brows, nose, eyes' corners, mouth corners): a
	// generic ellipsoid face, still valid and closed around the face.
	const Generated &g = generated();
	const int keep[] = { 0,  4,  8,  12, 16, 17, 21, 22, 26, 27, 30,
		             31, 35, 36, 39, 42, 45, 48, 51, 54, 57, 62 };
	ShapeVector s(2 * 22);
	for (int i = 0; i < 22; ++i) {
		s[2 * i] = g.mean[2 * keep[i]];
		s[2 * i + 1] = g.mean[2 * keep[i] + 1];
	}
	AvatarOptions o;
	o.faceVertices = 600;
	Result<AvatarMesh> m = generateAvatar(s, g.size, "custom22", o);
	ASSERT_TRUE(m) << m.error().message();
	EXPECT_EQ(m->landmarkVertex.size(), 22u);
	const std::map<Edge, int> edges = directedEdges(*m);
	for (const auto &[e, count] : edges) {
		if (m->face[e.first]) {
			ASSERT_TRUE(edges.count({ e.second, e.first }));
		}
	}
	// Also a square "face", whose corners the head's rim must grow to hold.
	ShapeVector square(8);
	square << 2, 2, 98, 2, 98, 98, 2, 98;
	Result<AvatarMesh> sq = generateAvatar(square, cv::Size(100, 100), "", o);
	ASSERT_TRUE(sq) << sq.error().message();
}

TEST(AvatarGenerator, RejectsBadShapes)
{
	const Generated &g = generated();
	const auto error = [](const Result<AvatarMesh> &r) {
		return r ? std::string() : r.error().message();
	};
	ShapeVector twenty = g.mean.head(40);
	EXPECT_NE(error(generateAvatar(twenty, g.size, "ibug68"))
	                  .find("the point scheme is ibug68 but the mean shape has 20 points"),
	          std::string::npos);
	ShapeVector line(6);
	line << 1, 1, 2, 2, 3, 3;
	EXPECT_NE(error(generateAvatar(line, cv::Size(10, 10), "")).find("collinear"),
	          std::string::npos);
	ShapeVector twice(8);
	twice << 1, 1, 5, 1, 5, 1, 3, 6;
	EXPECT_NE(
	        error(generateAvatar(twice, cv::Size(10, 10), "")).find("points 1 and 2 coincide"),
	        std::string::npos);
	EXPECT_NE(error(generateAvatar(g.mean, cv::Size(20, 20), "ibug68"))
	                  .find("does not lie in its 20x20 reference frame"),
	          std::string::npos);
}

} // namespace
} // namespace th
