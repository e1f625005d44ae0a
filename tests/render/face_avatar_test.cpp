// FaceAvatar: a trained model's parameters on its default avatar (Section 5.1),
// end to end through the binding, Eqs. (4)-(5) and the renderer.

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "golden_image.h"
#include "mesh_fixture.h"
#include "render/face_avatar.h"
#include "synthetic_face.h"

namespace th {
namespace {

class FaceAvatarTest : public ::testing::Test
{
protected:
	void SetUp() override
	{
		Result<std::unique_ptr<EglContext>> ctx = EglContext::create();
		if (!ctx)
			GTEST_SKIP() << ctx.error().message();
		context_ = std::move(*ctx);
	}

	std::unique_ptr<FaceAvatar> make(const FaceModel &model)
	{
		Result<AvatarMesh> mesh = FaceAvatar::defaultMesh(model);
		EXPECT_TRUE(mesh) << mesh.error().message();
		if (!mesh)
			return nullptr;
		FaceAvatarOptions o;
		o.render.width = 160;
		o.render.height = 120;
		Result<std::unique_ptr<FaceAvatar>> a = FaceAvatar::create(
		        *context_, model, std::move(*mesh), "the default avatar", o);
		EXPECT_TRUE(a) << a.error().message();
		return a ? std::move(*a) : nullptr;
	}

	std::unique_ptr<EglContext> context_;
};

// A fixed frame: each shape mode at a fixed share of its standard deviation,
// the first appearance mode at one.
Eigen::VectorXd goldenShape(const FaceModel &m)
{
	Eigen::VectorXd bs = Eigen::VectorXd::Zero(m.shape().numParams());
	const double share[] = { 1.2, -0.8, 0.6 };
	for (int k = 0; k < bs.size() && k < 3; ++k)
		bs[k] = share[k] * std::sqrt(m.shape().variances()[k]);
	return bs;
}

cv::Mat goldenTexture(const FaceModel &m)
{
	Eigen::VectorXd ba = Eigen::VectorXd::Zero(m.appearance().numParams());
	ba[0] = std::sqrt(static_cast<double>(m.appearance().variances()[0]));
	cv::Mat image;
	std::vector<float> scratch;
	m.shapeNormalisedImage(ba, image, scratch);
	return image;
}

TEST_F(FaceAvatarTest, AFixedModelParametersAndPoseMatchTheGoldenImage)
{
	const FaceModel &model = test::syntheticModel();
	std::unique_ptr<FaceAvatar> a = make(model);
	ASSERT_TRUE(a);
	cv::Mat out;
	ASSERT_TRUE(a->render(goldenShape(model), goldenTexture(model),
	                      poseMatrix(20.0, -5.0, 0.0, glm::vec3(0.0f)), out));
	test::expectMatchesGolden(out, "face_avatar_golden.png", a->glRenderer().glRenderer());
}

// Eq. (4) through the model: the constrained vertices land on the instance's
// landmarks, mapped into the mesh; non-face vertices stay at rest.
TEST_F(FaceAvatarTest, ConstrainedVerticesFollowTheShapeModelsLandmarks)
{
	const FaceModel &model = test::syntheticModel();
	std::unique_ptr<FaceAvatar> a = make(model);
	ASSERT_TRUE(a);
	const Eigen::VectorXd bs = goldenShape(model);
	cv::Mat out;
	ASSERT_TRUE(a->render(bs, goldenTexture(model), glm::mat4(1.0f), out));

	const ShapeVector instance = model.shape().instance(bs);
	const SimilarityTransform toReference =
	        alignSimilarity(model.shape().mean(), model.warp().reference());
	const ShapeVector reference = toReference.apply(instance);
	const AvatarMesh &mesh = a->mesh();
	const std::vector<float> &p = a->positions();
	double moved = 0;
	for (size_t i = 0; i < mesh.landmarkVertex.size(); ++i) {
		const size_t v = static_cast<size_t>(mesh.landmarkVertex[i]);
		const glm::dvec2 want =
		        a->binding().toMesh({ reference[static_cast<Eigen::Index>(2 * i)],
		                              reference[static_cast<Eigen::Index>(2 * i + 1)] });
		EXPECT_NEAR(p[3 * v], want.x, 1e-4) << "landmark " << i;
		EXPECT_NEAR(p[3 * v + 1], want.y, 1e-4) << "landmark " << i;
		EXPECT_FLOAT_EQ(p[3 * v + 2], mesh.positions[v].z) << "landmark " << i;
		moved = std::max(
		        moved, static_cast<double>(std::hypot(p[3 * v] - mesh.positions[v].x,
		                                              p[3 * v + 1] - mesh.positions[v].y)));
	}
	EXPECT_GT(moved, 1e-3) << "the frame's shape did not move the landmarks";
	for (size_t v = 0; v < mesh.numVertices(); ++v) {
		if (mesh.face[v])
			continue;
		for (int c = 0; c < 3; ++c)
			ASSERT_EQ(p[3 * v + static_cast<size_t>(c)], mesh.positions[v][c])
			        << "non-face vertex " << v << " moved";
	}
}

TEST_F(FaceAvatarTest, TheMeanShapeLeavesTheMeshAtRest)
{
	const FaceModel &model = test::syntheticModel();
	std::unique_ptr<FaceAvatar> a = make(model);
	ASSERT_TRUE(a);
	cv::Mat out;
	ASSERT_TRUE(a->render(Eigen::VectorXd::Zero(model.shape().numParams()),
	                      goldenTexture(model), glm::mat4(1.0f), out));
	const AvatarMesh &mesh = a->mesh();
	for (size_t v = 0; v < mesh.numVertices(); ++v)
		for (int c = 0; c < 3; ++c)
			ASSERT_NEAR(a->positions()[3 * v + static_cast<size_t>(c)],
			            mesh.positions[v][c], 1e-4)
			        << "vertex " << v;
}

TEST_F(FaceAvatarTest, RefusesAMeshForAnotherMarkupAndBadParameters)
{
	const FaceModel &model = test::syntheticModel(); // 22 points
	cv::Size size;
	const ShapeVector ibug = test::fixtureMeanShape(size);
	Result<AvatarMesh> other = generateAvatar(ibug, size, "ibug68");
	ASSERT_TRUE(other) << other.error().message();
	Result<std::unique_ptr<FaceAvatar>> a =
	        FaceAvatar::create(*context_, model, std::move(*other), "other.glb");
	ASSERT_FALSE(a);
	EXPECT_NE(a.error().message().find("other.glb"), std::string::npos) << a.error().message();
	EXPECT_NE(a.error().message().find("68"), std::string::npos) << a.error().message();
	EXPECT_NE(a.error().message().find("22"), std::string::npos) << a.error().message();

	std::unique_ptr<FaceAvatar> good = make(model);
	ASSERT_TRUE(good);
	cv::Mat out;
	Status s = good->render(Eigen::VectorXd::Zero(model.shape().numParams() + 1),
	                        goldenTexture(model), glm::mat4(1.0f), out);
	ASSERT_FALSE(s);
	EXPECT_NE(s.error().message().find("shape parameters"), std::string::npos);
}

} // namespace
} // namespace th
