#include <cmath>
#include <cstdlib>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "golden_image.h"
#include "platform/file.h"
#include "render/avatar_renderer.h"

namespace th {
namespace {

// A self-contained avatar: a curved face patch on a grid (the vertices inside
// an ellipse are face, the ring around it is skin-coloured head), above a box
// of "shoulders" with its own material. The face's texture coordinates map the
// patch onto a kTex x kTex reference frame whose mask is an ellipse a little
// smaller than the face, so the face's edge samples the padding.
constexpr int kGrid = 21;
constexpr int kTex = 96;
constexpr float kExtent = 1.2f; // the patch spans [-kExtent, kExtent]^2
const glm::vec4 kSkin(0.85f, 0.68f, 0.58f, 1.0f);
const glm::vec4 kShirt(0.25f, 0.35f, 0.7f, 1.0f);
const glm::vec3 kShirtFront(0.0f, -2.05f, 0.2f); // centre of the box's front face

struct TestAvatar {
	AvatarMesh mesh;
	std::vector<glm::vec2> uv;
	cv::Mat mask;
};

float patchDepth(float x, float y)
{
	return 0.4f * (1.0f - 0.35f * (x * x + y * y));
}

int gridVertex(int i, int j)
{
	return j * kGrid + i;
}

void addBox(AvatarMesh &m, glm::vec3 lo, glm::vec3 hi, glm::vec4 colour)
{
	// Four vertices per side, so each side has its own flat normal.
	const glm::vec3 n[6] = { { 1, 0, 0 },  { -1, 0, 0 }, { 0, 1, 0 },
		                 { 0, -1, 0 }, { 0, 0, 1 },  { 0, 0, -1 } };
	for (const glm::vec3 &normal : n) {
		// Two axes spanning the side.
		const glm::vec3 u =
		        std::abs(normal.x) > 0 ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
		const glm::vec3 v = glm::cross(normal, u);
		const glm::vec3 c = 0.5f * (lo + hi) + 0.5f * (hi - lo) * normal;
		const glm::vec3 h = 0.5f * (hi - lo);
		const auto base = static_cast<uint32_t>(m.positions.size());
		for (int k = 0; k < 4; ++k) {
			const float a = (k == 1 || k == 2) ? 1.0f : -1.0f;
			const float b = k >= 2 ? 1.0f : -1.0f;
			m.positions.push_back(c + a * u * h + b * v * h);
			m.normals.push_back(normal);
			m.colours.push_back(colour);
			m.face.push_back(0);
		}
		for (uint32_t t : { 0u, 1u, 2u, 0u, 2u, 3u })
			m.indices.push_back(base + t);
	}
}

TestAvatar makeAvatar()
{
	TestAvatar a;
	AvatarMesh &m = a.mesh;
	const float step = 2.0f * kExtent / (kGrid - 1);
	for (int j = 0; j < kGrid; ++j)
		for (int i = 0; i < kGrid; ++i) {
			const float x = -kExtent + step * static_cast<float>(i);
			const float y = kExtent - step * static_cast<float>(j);
			m.positions.emplace_back(x, y, patchDepth(x, y));
			const bool face = x * x + (y / 1.1f) * (y / 1.1f) <= 1.0f;
			m.face.push_back(face ? 1 : 0);
			m.colours.push_back(kSkin);
			// Reference pixels (centres at integers) to texture space.
			const float px = (x + kExtent) / (2 * kExtent) * (kTex - 1);
			const float py = (kExtent - y) / (2 * kExtent) * (kTex - 1);
			a.uv.emplace_back((px + 0.5f) / kTex, (py + 0.5f) / kTex);
		}
	for (int j = 0; j + 1 < kGrid; ++j)
		for (int i = 0; i + 1 < kGrid; ++i) {
			const auto v00 = static_cast<uint32_t>(gridVertex(i, j));
			const auto v10 = static_cast<uint32_t>(gridVertex(i + 1, j));
			const auto v01 = static_cast<uint32_t>(gridVertex(i, j + 1));
			const auto v11 = static_cast<uint32_t>(gridVertex(i + 1, j + 1));
			for (uint32_t v : { v00, v01, v11, v00, v11, v10 })
				m.indices.push_back(v);
		}
	// The grid's normals from its surface z = patchDepth(x, y).
	for (const glm::vec3 &p : m.positions)
		m.normals.push_back(glm::normalize(glm::vec3(0.28f * p.x, 0.28f * p.y, 1.0f)));
	addBox(m, { -2.2f, -2.8f, -0.6f }, { 2.2f, -1.3f, 0.2f }, kShirt);
	a.uv.resize(m.positions.size(), glm::vec2(0.0f));

	a.mask = cv::Mat(kTex, kTex, CV_8UC1, cv::Scalar(0));
	const float c = 0.5f * (kTex - 1);
	const float scale = (kTex - 1) / (2 * kExtent);
	cv::ellipse(
	        a.mask, cv::Point(static_cast<int>(c), static_cast<int>(c)),
	        cv::Size(static_cast<int>(0.93f * scale), static_cast<int>(0.93f * 1.1f * scale)),
	        0, 0, 360, cv::Scalar(255), cv::FILLED);
	return a;
}

// A face drawn with cv:: functions: skin, eyes, brows, nose and mouth, black
// outside the mask (as a shape-normalised image is).
cv::Mat faceImage(const cv::Mat &mask)
{
	cv::Mat img(kTex, kTex, CV_8UC3, cv::Scalar(120, 150, 210));
	for (int y = 0; y < kTex; ++y) // a vertical shading gradient
		img.row(y) -= cv::Scalar::all(y / 3);
	cv::circle(img, { 33, 36 }, 6, { 250, 250, 250 }, cv::FILLED, cv::LINE_AA);
	cv::circle(img, { 62, 36 }, 6, { 250, 250, 250 }, cv::FILLED, cv::LINE_AA);
	cv::circle(img, { 33, 36 }, 3, { 60, 40, 20 }, cv::FILLED, cv::LINE_AA);
	cv::circle(img, { 62, 36 }, 3, { 60, 40, 20 }, cv::FILLED, cv::LINE_AA);
	cv::line(img, { 25, 26 }, { 40, 25 }, { 40, 50, 70 }, 2, cv::LINE_AA);
	cv::line(img, { 55, 25 }, { 70, 26 }, { 40, 50, 70 }, 2, cv::LINE_AA);
	cv::line(img, { 48, 40 }, { 45, 56 }, { 70, 90, 150 }, 2, cv::LINE_AA);
	cv::ellipse(img, { 48, 68 }, { 14, 6 }, 0, 0, 360, { 50, 40, 170 }, cv::FILLED,
	            cv::LINE_AA);
	cv::line(img, { 35, 68 }, { 61, 68 }, { 30, 20, 80 }, 1, cv::LINE_AA);
	cv::Mat out(img.size(), img.type(), cv::Scalar::all(0));
	img.copyTo(out, mask);
	return out;
}

std::vector<float> flatten(const std::vector<glm::vec3> &p)
{
	std::vector<float> f;
	for (const glm::vec3 &v : p)
		f.insert(f.end(), { v.x, v.y, v.z });
	return f;
}

class AvatarRendererTest : public ::testing::Test
{
protected:
	// One context for the suite, destroyed after it (EglContext leaves the
	// display initialised: see egl_context.cpp).
	static void SetUpTestSuite()
	{
		if (context_ || skipReason_)
			return;
		auto ctx = EglContext::create();
		if (ctx)
			context_ = std::move(*ctx).release();
		else
			skipReason_ = new std::string(ctx.error().message());
	}
	static void TearDownTestSuite()
	{
		delete context_;
		context_ = nullptr;
		delete skipReason_;
		skipReason_ = nullptr;
	}
	void SetUp() override
	{
		if (!context_)
			GTEST_SKIP() << *skipReason_;
	}

	std::unique_ptr<AvatarRenderer> make(const TestAvatar &a, const RenderOptions &o)
	{
		auto r = AvatarRenderer::create(*context_, a.mesh, a.uv, a.mask, o);
		EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message());
		return r.ok() ? std::move(*r) : nullptr;
	}

	static EglContext *context_;
	static std::string *skipReason_;
};

EglContext *AvatarRendererTest::context_ = nullptr;
std::string *AvatarRendererTest::skipReason_ = nullptr;

RenderOptions small()
{
	RenderOptions o;
	o.width = 160;
	o.height = 120;
	return o;
}

glm::mat4 goldenPose()
{
	return poseMatrix(20.0, -8.0, 5.0, { 0.1f, 0.0f, 0.0f });
}

TEST_F(AvatarRendererTest, MatchesTheGoldenImage)
{
	const TestAvatar a = makeAvatar();
	RenderOptions o = small();
	o.samples = 4; // through the multisample resolve
	auto r = make(a, o);
	ASSERT_TRUE(r);
	const std::vector<float> p = flatten(a.mesh.positions);
	cv::Mat out;
	ASSERT_TRUE(r->render(p.data(), faceImage(a.mask), goldenPose(), out).ok());

	test::expectMatchesGolden(out, "avatar_golden.png", r->glRenderer());
}

TEST_F(AvatarRendererTest, RendersTheOutputSizeAsBgrReusingTheBuffer)
{
	const TestAvatar a = makeAvatar();
	auto r = make(a, small());
	ASSERT_TRUE(r);
	const std::vector<float> p = flatten(a.mesh.positions);
	const cv::Mat img = faceImage(a.mask);
	cv::Mat out(120, 160, CV_8UC3);
	const uint8_t *data = out.data;
	ASSERT_TRUE(r->render(p.data(), img, glm::mat4(1.0f), out).ok());
	EXPECT_EQ(out.type(), CV_8UC3);
	EXPECT_EQ(out.size(), cv::Size(160, 120));
	EXPECT_EQ(out.data, data);
	cv::Mat fresh; // allocated on the first call
	ASSERT_TRUE(r->render(p.data(), img, glm::mat4(1.0f), fresh).ok());
	EXPECT_EQ(fresh.size(), cv::Size(160, 120));
	// The corner is background.
	const cv::Vec3b bg = out.at<cv::Vec3b>(0, 0);
	const glm::vec3 want = r->options().background * 255.0f;
	EXPECT_NEAR(bg[0], want.b, 1.0);
	EXPECT_NEAR(bg[1], want.g, 1.0);
	EXPECT_NEAR(bg[2], want.r, 1.0);
}

TEST_F(AvatarRendererTest, RenderingAgainIsIdentical)
{
	const TestAvatar a = makeAvatar();
	auto r = make(a, small());
	ASSERT_TRUE(r);
	const std::vector<float> p = flatten(a.mesh.positions);
	const cv::Mat img = faceImage(a.mask);
	cv::Mat first, second;
	ASSERT_TRUE(r->render(p.data(), img, goldenPose(), first).ok());
	ASSERT_TRUE(r->render(p.data(), img, glm::mat4(1.0f), second).ok());
	ASSERT_TRUE(r->render(p.data(), img, goldenPose(), second).ok());
	EXPECT_EQ(cv::norm(first, second, cv::NORM_INF), 0.0);
}

// Face pixels are the texture's colour (unlit with faceLighting 0, in BGR
// order), the shoulders their material under the light.
TEST_F(AvatarRendererTest, FaceShowsTheTextureAndTheRestItsMaterial)
{
	const TestAvatar a = makeAvatar();
	RenderOptions o = small();
	o.faceLighting = 0.0f;
	o.ambient = 0.25f;
	o.lightDirection = { 0.6f, 0.0f, 0.8f };
	o.samples = 1;
	auto r = make(a, o);
	ASSERT_TRUE(r);
	const cv::Vec3b skin(40, 120, 200);
	cv::Mat img(kTex, kTex, CV_8UC3, cv::Scalar(0, 0, 0));
	img.setTo(cv::Scalar(skin[0], skin[1], skin[2]), a.mask);
	const std::vector<float> p = flatten(a.mesh.positions);
	cv::Mat out;
	ASSERT_TRUE(r->render(p.data(), img, glm::mat4(1.0f), out).ok());

	const glm::vec3 centre = r->project(a.mesh.positions[gridVertex(10, 10)], glm::mat4(1.0f));
	const cv::Vec3b face = out.at<cv::Vec3b>(cvRound(centre.y), cvRound(centre.x));
	for (int c = 0; c < 3; ++c)
		EXPECT_NEAR(face[c], skin[c], 1.0) << "channel " << c;

	const glm::vec3 shirt = r->project(kShirtFront, glm::mat4(1.0f));
	const cv::Vec3b s = out.at<cv::Vec3b>(cvRound(shirt.y), cvRound(shirt.x));
	const float light = o.ambient + (1.0f - o.ambient) * 0.8f;
	EXPECT_NEAR(s[0], kShirt.b * light * 255.0f, 1.5);
	EXPECT_NEAR(s[1], kShirt.g * light * 255.0f, 1.5);
	EXPECT_NEAR(s[2], kShirt.r * light * 255.0f, 1.5);

	// Padding: the face's edge is not darkened by the black outside the mask.
	// The leftmost face vertex of the middle row samples outside the mask.
	int edge = 0;
	while (!a.mesh.face[static_cast<size_t>(gridVertex(edge, 10))])
		++edge;
	const glm::vec3 e = r->project(a.mesh.positions[gridVertex(edge, 10)], glm::mat4(1.0f));
	const cv::Vec3b rim = out.at<cv::Vec3b>(cvRound(e.y), cvRound(e.x) + 1);
	EXPECT_NEAR(rim[2], skin[2], 3.0);
}

// The centroid of the bright pixels (all channels above 200).
cv::Point2d brightCentroid(const cv::Mat &bgr)
{
	cv::Mat bright;
	cv::inRange(bgr, cv::Scalar::all(200), cv::Scalar::all(255), bright);
	const cv::Moments m = cv::moments(bright, true);
	return m.m00 > 0 ? cv::Point2d(m.m10 / m.m00, m.m01 / m.m00) : cv::Point2d(-1, -1);
}

// Section 5.1: the texture is warped to the mesh's vertices, so a texel bound to
// a vertex goes where the vertex goes, under deformation and pose.
TEST_F(AvatarRendererTest, TheTextureFollowsTheMeshAndThePose)
{
	const TestAvatar a = makeAvatar();
	RenderOptions o;
	o.width = 320;
	o.height = 240;
	o.faceLighting = 0.0f;
	auto r = make(a, o);
	ASSERT_TRUE(r);
	const int marked = gridVertex(12, 8);
	cv::Mat img(kTex, kTex, CV_8UC3, cv::Scalar::all(0));
	img.setTo(cv::Scalar::all(60), a.mask);
	const glm::vec2 uv = a.uv[static_cast<size_t>(marked)] * static_cast<float>(kTex) - 0.5f;
	cv::circle(img, cv::Point(cvRound(uv.x), cvRound(uv.y)), 3, cv::Scalar::all(255),
	           cv::FILLED);

	std::vector<glm::vec3> moved = a.mesh.positions;
	const glm::vec3 at = moved[static_cast<size_t>(marked)];
	for (size_t v = 0; v < moved.size(); ++v) // a smooth bump, no fold-over
		if (a.mesh.face[v])
			moved[v].x +=
			        0.25f * std::exp(-glm::dot(moved[v] - at, moved[v] - at) / 0.25f);

	const glm::mat4 rest(1.0f), yaw = poseMatrix(25.0, 0.0, 0.0, glm::vec3(0.0f));
	struct Case {
		const std::vector<glm::vec3> *positions;
		glm::mat4 pose;
	} cases[] = { { &a.mesh.positions, rest }, { &moved, rest }, { &moved, yaw } };
	std::vector<cv::Point2d> seen;
	cv::Mat out;
	for (const Case &c : cases) {
		const std::vector<float> p = flatten(*c.positions);
		ASSERT_TRUE(r->render(p.data(), img, c.pose, out).ok());
		const cv::Point2d centroid = brightCentroid(out);
		const glm::vec3 want =
		        r->project((*c.positions)[static_cast<size_t>(marked)], c.pose);
		EXPECT_NEAR(centroid.x, want.x, 1.0);
		EXPECT_NEAR(centroid.y, want.y, 1.0);
		seen.push_back(centroid);
	}
	EXPECT_GT(seen[1].x - seen[0].x, 5.0); // the bump carried the texel right
	EXPECT_GT(seen[2].x - seen[1].x, 5.0); // yaw turns the face to the viewer's right
}

// Culling keeps exactly the triangles that face the camera: the test avatar is
// wound counter-clockwise outward, so culling changes nothing.
TEST_F(AvatarRendererTest, CullingDropsOnlyTheBackFaces)
{
	const TestAvatar a = makeAvatar();
	RenderOptions o = small();
	auto culled = make(a, o);
	o.cullBackFaces = false;
	auto all = make(a, o);
	ASSERT_TRUE(culled && all);
	const std::vector<float> p = flatten(a.mesh.positions);
	const cv::Mat img = faceImage(a.mask);
	cv::Mat x, y;
	for (double yaw : { 0.0, 40.0 }) {
		const glm::mat4 pose = poseMatrix(yaw, 10, 0, glm::vec3(0.0f));
		ASSERT_TRUE(culled->render(p.data(), img, pose, x).ok());
		ASSERT_TRUE(all->render(p.data(), img, pose, y).ok());
		EXPECT_EQ(cv::norm(x, y, cv::NORM_INF), 0.0) << "yaw " << yaw;
	}
	// Wound the other way, the front faces are the ones culled.
	TestAvatar flipped = makeAvatar();
	for (size_t t = 0; t < flipped.mesh.indices.size(); t += 3)
		std::swap(flipped.mesh.indices[t + 1], flipped.mesh.indices[t + 2]);
	auto inside = make(flipped, small());
	ASSERT_TRUE(inside);
	ASSERT_TRUE(inside->render(p.data(), img, glm::mat4(1.0f), x).ok());
	ASSERT_TRUE(all->render(p.data(), img, glm::mat4(1.0f), y).ok());
	EXPECT_LT(cv::PSNR(x, y), 20.0);
}

TEST_F(AvatarRendererTest, MultisamplingSmoothsOnlyTheEdges)
{
	const TestAvatar a = makeAvatar();
	RenderOptions o = small();
	auto one = make(a, o);
	o.samples = 4;
	auto four = make(a, o);
	ASSERT_TRUE(one && four);
	EXPECT_EQ(one->samples(), 1);
	EXPECT_EQ(four->samples(), 4);
	const std::vector<float> p = flatten(a.mesh.positions);
	const cv::Mat img = faceImage(a.mask);
	cv::Mat x, y;
	ASSERT_TRUE(one->render(p.data(), img, goldenPose(), x).ok());
	ASSERT_TRUE(four->render(p.data(), img, goldenPose(), y).ok());
	EXPECT_GT(cv::norm(x, y, cv::NORM_INF), 0.0);
	EXPECT_GT(cv::PSNR(x, y), 28.0);
}

TEST_F(AvatarRendererTest, CloseUpFramesTheFace)
{
	const TestAvatar a = makeAvatar();
	RenderOptions o = small();
	auto bust = make(a, o);
	o.closeUp = true;
	auto close = make(a, o);
	ASSERT_TRUE(bust && close);
	// The face's centre moves to the picture's centre, and the face grows.
	const glm::vec3 c =
	        close->project(glm::vec3(0.0f, 0.0f, patchDepth(0, 0)), glm::mat4(1.0f));
	EXPECT_NEAR(c.x, 79.5f, 1.0f);
	EXPECT_NEAR(c.y, 59.5f, 6.0f); // the box's centre is behind the patch's apex
	auto width = [](const AvatarRenderer &r) {
		return r.project({ 1.0f, 0.0f, patchDepth(1, 0) }, glm::mat4(1.0f)).x -
		       r.project({ -1.0f, 0.0f, patchDepth(-1, 0) }, glm::mat4(1.0f)).x;
	};
	EXPECT_GT(width(*close), 1.5f * width(*bust));
	EXPECT_EQ(close->centre(), bust->centre()); // the pose still turns the whole mesh
}

// With recomputed normals, a face at rest looks as with its computed rest
// normals, and a deformed one is lit by its new shape.
TEST_F(AvatarRendererTest, RecomputedNormalsFollowTheDeformation)
{
	TestAvatar a = makeAvatar();
	a.mesh.normals.clear(); // computed from the triangles
	RenderOptions o = small();
	o.faceLighting = 1.0f;
	auto rest = make(a, o);
	o.recomputeNormals = true;
	auto recomputed = make(a, o);
	ASSERT_TRUE(rest && recomputed);
	const cv::Mat img = faceImage(a.mask);
	std::vector<float> p = flatten(a.mesh.positions);
	cv::Mat x, y;
	ASSERT_TRUE(rest->render(p.data(), img, glm::mat4(1.0f), x).ok());
	ASSERT_TRUE(recomputed->render(p.data(), img, glm::mat4(1.0f), y).ok());
	EXPECT_EQ(cv::norm(x, y, cv::NORM_INF), 0.0);
	for (size_t v = 0; v < a.mesh.numVertices(); ++v) // tilt the face in depth
		if (a.mesh.face[v])
			p[3 * v + 2] += 0.6f * a.mesh.positions[v].x;
	ASSERT_TRUE(rest->render(p.data(), img, glm::mat4(1.0f), x).ok());
	ASSERT_TRUE(recomputed->render(p.data(), img, glm::mat4(1.0f), y).ok());
	EXPECT_GT(cv::norm(x, y, cv::NORM_INF), 20.0);
}

TEST_F(AvatarRendererTest, YawChangesThePicture)
{
	const TestAvatar a = makeAvatar();
	auto r = make(a, small());
	ASSERT_TRUE(r);
	const std::vector<float> p = flatten(a.mesh.positions);
	const cv::Mat img = faceImage(a.mask);
	cv::Mat front, left, right;
	ASSERT_TRUE(r->render(p.data(), img, glm::mat4(1.0f), front).ok());
	ASSERT_TRUE(r->render(p.data(), img, poseMatrix(-25, 0, 0, glm::vec3(0.0f)), left).ok());
	ASSERT_TRUE(r->render(p.data(), img, poseMatrix(25, 0, 0, glm::vec3(0.0f)), right).ok());
	EXPECT_LT(cv::PSNR(front, left), 25.0);
	EXPECT_LT(cv::PSNR(front, right), 25.0);
	EXPECT_LT(cv::PSNR(left, right), 25.0);
	// The picture of +25 degrees is nearly the mirror image of -25's (the
	// avatar is symmetric but its texture and light are not: only nearly).
	cv::Mat mirrored;
	cv::flip(left, mirrored, 1);
	EXPECT_GT(cv::PSNR(mirrored, right), cv::PSNR(left, right));
}

TEST_F(AvatarRendererTest, BadInputIsAClearError)
{
	const TestAvatar a = makeAvatar();
	auto expectInvalid = [&](const AvatarMesh &mesh, const std::vector<glm::vec2> &uv,
	                         const cv::Mat &mask, const RenderOptions &o, const char *what) {
		auto r = AvatarRenderer::create(*context_, mesh, uv, mask, o);
		ASSERT_FALSE(r.ok()) << what;
		EXPECT_EQ(r.error().code(), ErrorCode::InvalidArgument) << what;
		EXPECT_NE(r.error().message().find("avatar renderer"), std::string::npos)
		        << r.error().message();
	};
	RenderOptions o = small();
	o.width = 0;
	expectInvalid(a.mesh, a.uv, a.mask, o, "zero width");
	o = small();
	o.height = -4;
	expectInvalid(a.mesh, a.uv, a.mask, o, "negative height");
	std::vector<glm::vec2> shortUv(a.uv.begin(), a.uv.end() - 1);
	expectInvalid(a.mesh, shortUv, a.mask, small(), "texcoord count");
	expectInvalid(a.mesh, a.uv, cv::Mat(kTex, kTex, CV_32FC1, cv::Scalar(1)), small(),
	              "mask type");
	expectInvalid(a.mesh, a.uv, cv::Mat(), small(), "no mask");
	AvatarMesh broken = a.mesh;
	broken.indices.back() = static_cast<uint32_t>(broken.numVertices());
	expectInvalid(broken, a.uv, a.mask, small(), "index past the end");
	broken = a.mesh;
	broken.face.pop_back();
	expectInvalid(broken, a.uv, a.mask, small(), "face flags");
	o = small();
	o.width = 1 << 20;
	auto huge = AvatarRenderer::create(*context_, a.mesh, a.uv, a.mask, o);
	ASSERT_FALSE(huge.ok());
	EXPECT_EQ(huge.error().code(), ErrorCode::Unsupported);

	auto r = make(a, small());
	ASSERT_TRUE(r);
	const std::vector<float> p = flatten(a.mesh.positions);
	cv::Mat out;
	auto wrongSize =
	        r->render(p.data(), cv::Mat(kTex, kTex + 2, CV_8UC3), glm::mat4(1.0f), out);
	ASSERT_FALSE(wrongSize.ok());
	EXPECT_EQ(wrongSize.error().code(), ErrorCode::InvalidArgument);
	EXPECT_NE(wrongSize.error().message().find("96x96"), std::string::npos)
	        << wrongSize.error().message();
	EXPECT_FALSE(r->render(p.data(), cv::Mat(kTex, kTex, CV_8UC4), glm::mat4(1.0f), out).ok());
	EXPECT_FALSE(r->render(nullptr, faceImage(a.mask), glm::mat4(1.0f), out).ok());
}

// poseMatrix and poseFromSimilarity need no GL.
TEST(PoseMatrix, FollowsTheDocumentedAxesAndSigns)
{
	auto apply = [](const glm::mat4 &m, glm::vec3 p) {
		return glm::vec3(m * glm::vec4(p, 1.0f));
	};
	const glm::vec3 forward(0.0f, 0.0f, 1.0f);
	const glm::vec3 yawed = apply(poseMatrix(90, 0, 0, glm::vec3(0.0f)), forward);
	EXPECT_NEAR(yawed.x, 1.0f, 1e-6f); // towards the viewer's right
	EXPECT_NEAR(yawed.z, 0.0f, 1e-6f);
	const glm::vec3 pitched = apply(poseMatrix(0, 30, 0, glm::vec3(0.0f)), forward);
	EXPECT_NEAR(pitched.y, -0.5f, 1e-6f); // looks down
	const glm::vec3 rolled = apply(poseMatrix(0, 0, 90, glm::vec3(0.0f)), glm::vec3(1, 0, 0));
	EXPECT_NEAR(rolled.y, 1.0f, 1e-6f); // counter-clockwise as seen
	const glm::vec3 moved = apply(poseMatrix(0, 0, 0, { 1.0f, 2.0f, 3.0f }), glm::vec3(0.0f));
	EXPECT_EQ(moved, glm::vec3(1.0f, 2.0f, 3.0f));
	// Roll first, then pitch, then yaw.
	const glm::mat4 all = poseMatrix(30, 20, 10, glm::vec3(0.0f));
	const glm::mat4 composed = poseMatrix(30, 0, 0, glm::vec3(0.0f)) *
	                           poseMatrix(0, 20, 0, glm::vec3(0.0f)) *
	                           poseMatrix(0, 0, 10, glm::vec3(0.0f));
	for (int c = 0; c < 4; ++c)
		for (int k = 0; k < 4; ++k)
			EXPECT_NEAR(all[c][k], composed[c][k], 1e-6f);
}

TEST(PoseFromSimilarity, IsRelativeToTheMeanPose)
{
	const SimilarityTransform mean = SimilarityTransform::fromScaleAngle(2.0, 0.1, 320, 240);
	const glm::mat4 same = poseFromSimilarity(mean, mean, 0.01);
	for (int c = 0; c < 4; ++c)
		for (int k = 0; k < 4; ++k)
			EXPECT_NEAR(same[c][k], c == k ? 1.0f : 0.0f, 1e-6f);

	// Twice the size, turned 10 degrees clockwise on screen (positive in image
	// coordinates, y down), 50 pixels right and 20 up.
	const double ten = 10.0 * M_PI / 180.0;
	const SimilarityTransform moved =
	        SimilarityTransform::fromScaleAngle(4.0, 0.1 + ten, 370, 220);
	const glm::mat4 m = poseFromSimilarity(moved, mean, 0.01);
	const glm::vec3 origin(m * glm::vec4(0, 0, 0, 1));
	EXPECT_NEAR(origin.x, 0.5f, 1e-5f);
	EXPECT_NEAR(origin.y, 0.2f, 1e-5f);
	const glm::vec3 x = glm::vec3(m * glm::vec4(1, 0, 0, 1)) - origin;
	EXPECT_NEAR(glm::length(x), 2.0f, 1e-5f);
	EXPECT_NEAR(std::atan2(x.y, x.x), -ten, 1e-5); // clockwise as seen
}

} // namespace
} // namespace th
