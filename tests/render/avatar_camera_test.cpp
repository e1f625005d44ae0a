// The avatar's geometry apart from OpenGL: the camera framing, the poses, and
// the texture coordinates of the seam between face and head.

#include <vector>

#include <gtest/gtest.h>

#include "render/avatar_camera.h"
#include "render/seam_texcoords.h"

namespace th {
namespace {

// A box from (-2, -1, -0.5) to (2, 1, 0.5) whose front-left corner region is face.
AvatarMesh boxMesh()
{
	AvatarMesh m;
	for (float x : { -2.0f, 2.0f })
		for (float y : { -1.0f, 1.0f })
			for (float z : { -0.5f, 0.5f })
				m.positions.push_back({ x, y, z });
	m.face.assign(m.positions.size(), 0);
	m.indices = { 0, 1, 2 };
	return m;
}

TEST(AvatarCameraTest, TheBoxCentreIsThePictureCentreAndTheBoxFits)
{
	const AvatarMesh mesh = boxMesh();
	const CameraFraming c = frameCamera(mesh, 640, 480, 25.0f, 1.1f, false);
	EXPECT_EQ(c.centre, glm::vec3(0.0f));
	const glm::vec3 centre = c.project({ 0, 0, 0 }, glm::mat4(1.0f), 640, 480);
	EXPECT_NEAR(centre.x, 319.5f, 1e-3f);
	EXPECT_NEAR(centre.y, 239.5f, 1e-3f);
	EXPECT_GT(centre.z, 0.0f);
	EXPECT_LT(centre.z, 1.0f);
	// The front face (z = 0.5) fits with a margin of 1.1 in its tighter
	// direction (x: 4 wide in a 4:3 picture against 2 high).
	float minX = 1e9f, maxX = -1e9f, minY = 1e9f, maxY = -1e9f;
	for (const glm::vec3 &p : mesh.positions) {
		const glm::vec3 q = c.project(p, glm::mat4(1.0f), 640, 480);
		minX = std::min(minX, q.x), maxX = std::max(maxX, q.x);
		minY = std::min(minY, q.y), maxY = std::max(maxY, q.y);
	}
	EXPECT_GE(minX, 0.0f);
	EXPECT_LE(maxX, 640.0f);
	EXPECT_NEAR((maxX - minX) / 640.0f, 1.0f / 1.1f, 0.01f);
	// y down: the top of the box (y = 1) is the top of the picture.
	EXPECT_LT(c.project({ 0, 1, 0.5f }, glm::mat4(1.0f), 640, 480).y, 239.5f);
}

TEST(AvatarCameraTest, ACloseUpFramesTheFace)
{
	AvatarMesh mesh = boxMesh();
	const CameraFraming whole = frameCamera(mesh, 640, 480, 25.0f, 1.1f, true);
	mesh.face[4] = mesh.face[5] = 1; // (2, -1, +/-0.5)
	mesh.positions.push_back({ 1.5f, -0.5f, 0.5f });
	mesh.face.push_back(1);
	const CameraFraming close = frameCamera(mesh, 640, 480, 25.0f, 1.1f, true);
	// Without face vertices a close-up is the whole box; with them the face
	// region's centre is the picture's, and poses still turn about the box's centre.
	EXPECT_EQ(whole.centre, glm::vec3(0.0f));
	const glm::vec3 faceCentre =
	        close.project({ 1.75f, -0.75f, 0.0f }, glm::mat4(1.0f), 640, 480);
	EXPECT_NEAR(faceCentre.x, 319.5f, 1.0f);
	EXPECT_NEAR(faceCentre.y, 239.5f, 1.0f);
	EXPECT_NEAR(close.centre.x, 0.0f, 1e-6f);
}

TEST(AvatarCameraTest, PosesTurnTheWayTheirNamesSay)
{
	EXPECT_EQ(poseMatrix(0, 0, 0, glm::vec3(0.0f)), glm::mat4(1.0f));
	// Yaw +90: the face (+z) turns towards +x.
	const glm::vec4 nose = poseMatrix(90, 0, 0, glm::vec3(0.0f)) * glm::vec4(0, 0, 1, 1);
	EXPECT_NEAR(nose.x, 1.0f, 1e-6f);
	EXPECT_NEAR(nose.z, 0.0f, 1e-6f);
	// Pitch +90: looking down, the face turns towards -y.
	const glm::vec4 down = poseMatrix(0, 90, 0, glm::vec3(0.0f)) * glm::vec4(0, 0, 1, 1);
	EXPECT_NEAR(down.y, -1.0f, 1e-6f);

	SimilarityTransform mean;
	mean.a = 1.0; // scale 1 + a = 2
	mean.tx = 100;
	mean.ty = 50;
	EXPECT_EQ(poseFromSimilarity(mean, mean, 0.01), glm::mat4(1.0f));
	SimilarityTransform moved = mean;
	moved.a = 3.0; // twice the scale
	moved.tx = 110;
	moved.ty = 40; // up in the image
	const glm::vec4 o = poseFromSimilarity(moved, mean, 0.01) * glm::vec4(1, 0, 0, 1);
	EXPECT_NEAR(o.x, 2.0f + 0.1f, 1e-5f);
	EXPECT_NEAR(o.y, 0.1f, 1e-5f) << "image y is down, mesh y up";
}

TEST(SeamTexcoordsTest, SeamVerticesTakeTheirFaceNeighboursMean)
{
	// 0, 1 face; 2 shares a triangle with both; 3 shares one with 1 only
	// (twice); 4 with none.
	AvatarMesh m;
	m.positions.assign(5, glm::vec3(0.0f));
	m.face = { 1, 1, 0, 0, 0 };
	m.indices = { 0, 1, 2, 1, 3, 2, 1, 3, 4 };
	const std::vector<glm::vec2> uv = {
		{ 0.2f, 0.4f }, { 0.6f, 0.8f }, { 9, 9 }, { 9, 9 }, { 9, 9 }
	};
	const std::vector<glm::vec2> t = seamTexcoords(m, uv);
	ASSERT_EQ(t.size(), 5u);
	EXPECT_EQ(t[0], uv[0]);
	EXPECT_EQ(t[1], uv[1]);
	// Vertex 2 sees 0 and 1 in the first triangle, 1 in the second.
	EXPECT_NEAR(t[2].x, (0.2f + 0.6f + 0.6f) / 3, 1e-6f);
	EXPECT_NEAR(t[2].y, (0.4f + 0.8f + 0.8f) / 3, 1e-6f);
	EXPECT_EQ(t[3], uv[1]);
	EXPECT_EQ(t[4], uv[1]) << "vertex 4 shares the last triangle with face vertex 1";
}

} // namespace
} // namespace th
