// render_bench: the avatar's per-frame rendering (Section 5.1) at 640x480 on
// whatever EGL gives (llvmpipe here): the face texture's padding and upload,
// render() (positions upload, texture, draw, read-back to BGR) with and without
// 4x multisampling, and the whole frame with the RBF deformation (Eqs. 4-5) of a
// ~10,000-vertex face. The target (docs/benchmarks.md): deformation + upload +
// render + read-back at >= 120 frames per second, i.e. BM_Frame at most 8.3 ms (frames
// per second = 1000 / ms). Google Benchmark, five repetitions of each frame
// benchmark with their minimum (the machine is shared); the GL_RENDERER string
// is in the context ("renderer").
//
// Two meshes, neither needing a trained model: the project's default avatar
// (generateAvatar, 10,000 face vertices) bound to the fixture talker's mean
// shape, as `synth --avatar default` renders it; and a procedural one, a 100 x
// 100 grid of face vertices on a curved patch, a ring of head around it and a
// box of shoulders, with 68 constrained vertices spread over the face.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "render/avatar_binding.h"
#include "render/avatar_generator.h"
#include "render/avatar_renderer.h"
#include "render/egl_context.h"
#include "render/face_texture.h"
#include "render/rbf_deformer.h"
#include "tests/render/mesh_fixture.h"

namespace th {
namespace {

constexpr int kFaceGrid = 100; // 10,000 face vertices
constexpr int kRing = 12;      // grid columns of head on each side
constexpr int kTex = 200;      // the shape-normalised image

struct Scene {
	std::unique_ptr<EglContext> context;
	AvatarMesh mesh;
	std::vector<glm::vec2> uv;
	cv::Mat mask;
	cv::Mat image;
	RbfDeformer deformer;
	std::vector<float> displacements; // one frame's, N x 3
	std::string error;
};

void addBox(AvatarMesh &m, glm::vec3 lo, glm::vec3 hi)
{
	const auto base = static_cast<uint32_t>(m.positions.size());
	for (int k = 0; k < 8; ++k) {
		m.positions.emplace_back(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y,
		                         k & 4 ? hi.z : lo.z);
		m.colours.emplace_back(0.2f, 0.28f, 0.45f, 1.0f);
		m.face.push_back(0);
	}
	const uint32_t quads[6][4] = { { 0, 1, 3, 2 }, { 4, 6, 7, 5 }, { 0, 4, 5, 1 },
		                       { 2, 3, 7, 6 }, { 0, 2, 6, 4 }, { 1, 5, 7, 3 } };
	for (const auto &q : quads)
		for (uint32_t t : { q[0], q[1], q[2], q[0], q[2], q[3] })
			m.indices.push_back(base + t);
}

Scene makeScene()
{
	Scene s;
	auto ctx = EglContext::create();
	if (!ctx) {
		s.error = ctx.error().message();
		return s;
	}
	s.context = std::move(*ctx);

	AvatarMesh &m = s.mesh;
	const int n = kFaceGrid + 2 * kRing;
	const float half = 1.0f + 2.0f * kRing / kFaceGrid; // the face is [-1, 1]^2
	const float step = 2.0f * half / static_cast<float>(n - 1);
	for (int j = 0; j < n; ++j)
		for (int i = 0; i < n; ++i) {
			const float x = -half + step * static_cast<float>(i);
			const float y = half - step * static_cast<float>(j);
			m.positions.emplace_back(x, y, 0.5f * std::exp(-0.5f * (x * x + y * y)));
			const bool face = i >= kRing && i < kRing + kFaceGrid && j >= kRing &&
			                  j < kRing + kFaceGrid;
			m.face.push_back(face ? 1 : 0);
			m.colours.emplace_back(0.8f, 0.62f, 0.52f, 1.0f);
			s.uv.emplace_back((x + 1.0f) * 0.5f, (1.0f - y) * 0.5f);
		}
	for (int j = 0; j + 1 < n; ++j)
		for (int i = 0; i + 1 < n; ++i) {
			const auto v = static_cast<uint32_t>(j * n + i);
			const auto w = static_cast<uint32_t>(n);
			for (uint32_t t : { v, v + w, v + w + 1, v, v + w + 1, v + 1 })
				m.indices.push_back(t);
		}
	addBox(m, { -2.5f, -3.6f, -0.8f }, { 2.5f, -half - 0.1f, 0.3f });
	s.uv.resize(m.positions.size(), glm::vec2(0.0f));
	m.normals = computeVertexNormals(m);
	// 68 constrained vertices, a jittered 9 x 8 lattice over the face (minus 4).
	std::mt19937 rng(5);
	for (int k = 0; k < 68; ++k) {
		const int gi = kRing + 6 + (k % 9) * 11 + static_cast<int>(rng() % 3);
		const int gj = kRing + 6 + (k / 9) * 12 + static_cast<int>(rng() % 3);
		m.landmarkVertex.push_back(gj * n + gi);
	}
	m.pointScheme = "ibug68";
	if (Status st = m.validate("render_bench mesh"); !st) {
		s.error = st.error().message();
		return s;
	}

	s.mask = cv::Mat(kTex, kTex, CV_8UC1, cv::Scalar(0));
	cv::ellipse(s.mask, { kTex / 2, kTex / 2 }, { kTex / 2 - 8, kTex / 2 - 4 }, 0, 0, 360,
	            cv::Scalar(255), cv::FILLED);
	s.image = cv::Mat(kTex, kTex, CV_8UC3, cv::Scalar::all(0));
	cv::randu(s.image, cv::Scalar::all(40), cv::Scalar::all(230));
	s.image.setTo(cv::Scalar::all(0), s.mask == 0);

	// About 64 reference pixels over a 2-unit face of 200 pixels.
	auto deformer = RbfDeformer::create(m, 2.0 / kTex);
	if (!deformer) {
		s.error = deformer.error().message();
		return s;
	}
	s.deformer = std::move(*deformer);
	std::uniform_real_distribution<float> jitter(-0.02f, 0.02f);
	for (size_t k = 0; k < 3 * m.landmarkVertex.size(); ++k)
		s.displacements.push_back(k % 3 == 2 ? 0.0f : jitter(rng));
	return s;
}

// The default avatar on the fixture talker's reference frame (about 200
// pixels wide), the mouth opened a little for the frame's shape.
Scene makeDefaultAvatar()
{
	Scene s;
	auto ctx = EglContext::create();
	if (!ctx) {
		s.error = ctx.error().message();
		return s;
	}
	s.context = std::move(*ctx);
	cv::Size size;
	const ShapeVector mean = test::fixtureMeanShape(size, 80.0);
	AvatarOptions options;
	options.faceVertices = 10000;
	auto mesh = generateAvatar(mean, size, "ibug68", options);
	if (!mesh) {
		s.error = mesh.error().message();
		return s;
	}
	s.mesh = std::move(*mesh);
	auto binding = AvatarBinding::create(s.mesh, mean, size, "default avatar");
	if (!binding) {
		s.error = binding.error().message();
		return s;
	}
	s.uv = binding->texCoords();
	auto deformer = RbfDeformer::create(s.mesh, *binding);
	if (!deformer) {
		s.error = deformer.error().message();
		return s;
	}
	s.deformer = std::move(*deformer);
	ShapeVector shape = mean;
	for (int i = 48; i < 68; ++i) // iBUG 68: the mouth, lower lip down
		if (i >= 55 && i <= 59)
			shape[2 * i + 1] += 6.0;
	s.displacements.resize(3 * static_cast<size_t>(binding->numPoints()));
	binding->displacements(shape, s.displacements.data());

	std::vector<cv::Point> points, hull;
	for (int i = 0; i < binding->numPoints(); ++i)
		points.emplace_back(cvRound(mean[2 * i]), cvRound(mean[2 * i + 1]));
	cv::convexHull(points, hull);
	s.mask = cv::Mat(size, CV_8UC1, cv::Scalar(0));
	cv::fillConvexPoly(s.mask, hull, cv::Scalar(255));
	s.image = cv::Mat(size, CV_8UC3, cv::Scalar::all(0));
	cv::randu(s.image, cv::Scalar::all(40), cv::Scalar::all(230));
	s.image.setTo(cv::Scalar::all(0), s.mask == 0);
	return s;
}

Scene &defaultAvatar()
{
	static Scene s = makeDefaultAvatar();
	return s;
}

Scene &scene()
{
	static Scene s = makeScene();
	return s;
}

// Arg 0 of every benchmark: the scene (0: the default avatar, 1: the grid).
Scene &sceneOf(benchmark::State &state)
{
	return state.range(0) == 0 ? defaultAvatar() : scene();
}

bool ready(benchmark::State &state)
{
	Scene &s = sceneOf(state);
	if (!s.error.empty()) {
		state.SkipWithError(s.error.c_str());
		return false;
	}
	state.SetLabel(std::string(state.range(0) == 0 ? "default avatar" : "grid") + ", " +
	               std::to_string(s.mesh.numVertices()) + " vertices, " +
	               std::to_string(s.mesh.numTriangles()) + " triangles");
	return true;
}

std::unique_ptr<AvatarRenderer> renderer(Scene &s, int samples, bool recomputeNormals)
{
	RenderOptions o;
	o.samples = samples;
	o.recomputeNormals = recomputeNormals;
	auto r = AvatarRenderer::create(*s.context, s.mesh, s.uv, s.mask, o);
	if (!r) {
		std::fprintf(stderr, "render_bench: %s\n", r.error().message().c_str());
		return nullptr;
	}
	return std::move(*r);
}

// The machine is shared: the minimum over repetitions is the figure least
// disturbed by other work.
double minimum(const std::vector<double> &v)
{
	return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
}

void BM_FaceTextureUpload(benchmark::State &state)
{
	if (!ready(state))
		return;
	Scene &s = sceneOf(state);
	if (auto st = s.context->makeCurrent(); !st) {
		state.SkipWithError(st.error().message().c_str());
		return;
	}
	auto texture = FaceTexture::create(s.mask);
	if (!texture) {
		state.SkipWithError(texture.error().message().c_str());
		return;
	}
	for (auto _ : state) {
		Status st = (*texture)->update(s.image);
		benchmark::DoNotOptimize(st);
	}
	state.counters["texels"] = static_cast<double>(s.mask.total());
	state.counters["padded"] = static_cast<double>((*texture)->padding().paddedPixels());
}
BENCHMARK(BM_FaceTextureUpload)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// One frame at 640x480: with deform (arg 1) the RBF deformation first, then
// render(): positions upload, texture padding and upload, draw, read-back to
// BGR. Arg 2: MSAA samples; arg 3: recompute the face's normals.
void BM_Frame(benchmark::State &state)
{
	if (!ready(state))
		return;
	Scene &s = sceneOf(state);
	const bool deform = state.range(1) != 0;
	auto r = renderer(s, static_cast<int>(state.range(2)), state.range(3) != 0);
	if (!r) {
		state.SkipWithError("no renderer");
		return;
	}
	std::vector<float> p(&s.mesh.positions.data()->x,
	                     &s.mesh.positions.data()->x + 3 * s.mesh.numVertices());
	const glm::mat4 pose = poseMatrix(15, 0, 0, glm::vec3(0.0f));
	cv::Mat out;
	for (auto _ : state) {
		if (deform)
			s.deformer.deform(s.displacements.data(), p.data());
		Status st = r->render(p.data(), s.image, pose, out);
		benchmark::DoNotOptimize(st);
		benchmark::DoNotOptimize(out.data);
	}
}
BENCHMARK(BM_Frame)
        ->ArgNames({ "scene", "deform", "samples", "normals" })
        ->Args({ 0, 1, 1, 0 })
        ->Args({ 0, 1, 4, 0 })
        ->Args({ 0, 1, 1, 1 })
        ->Args({ 0, 0, 1, 0 })
        ->Args({ 1, 1, 1, 0 })
        ->Args({ 1, 1, 4, 0 })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->Repetitions(5)
        ->ComputeStatistics("min", minimum);

} // namespace
} // namespace th

int main(int argc, char **argv)
{
	benchmark::Initialize(&argc, argv);
	const th::Scene &s = th::defaultAvatar();
	benchmark::AddCustomContext("renderer", s.context ? s.context->glRenderer() : s.error);
	benchmark::RunSpecifiedBenchmarks();
	benchmark::Shutdown();
	return 0;
}
