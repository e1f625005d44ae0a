// deform_bench: the per-frame cost of the avatar's RBF deformation (Eqs. 4-5,
// Section 5.1) on the default avatar generated at ~10,000 face vertices over the
// fixture talker's 68-point mean shape: Eq. (4)'s displacements, the deformation
// itself (the target is under 0.5 ms per frame), and recomputing the vertex
// normals of the deformed mesh, which a lit renderer would add. Also the one-off
// cost of building the deformer. Google Benchmark; single thread.

#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "render/avatar_binding.h"
#include "render/avatar_generator.h"
#include "render/rbf_deformer.h"
#include "tests/render/mesh_fixture.h"

namespace th {
namespace {

struct Setup {
	cv::Size size;
	ShapeVector mean;
	AvatarMesh mesh;
	AvatarBinding binding;
	RbfDeformer deformer;
	size_t faceVertices = 0;
	bool ok = false;
};

const Setup &setup()
{
	static const Setup s = [] {
		Setup out;
		out.mean = test::fixtureMeanShape(out.size);
		AvatarOptions options;
		options.faceVertices = 10000;
		Result<AvatarMesh> mesh = generateAvatar(out.mean, out.size, "ibug68", options);
		if (!mesh)
			return out;
		out.mesh = std::move(*mesh);
		for (uint8_t f : out.mesh.face)
			out.faceVertices += f;
		Result<AvatarBinding> b =
		        AvatarBinding::create(out.mesh, out.mean, out.size, "bench");
		if (!b)
			return out;
		out.binding = std::move(*b);
		Result<RbfDeformer> d = RbfDeformer::create(out.mesh, out.binding);
		if (!d)
			return out;
		out.deformer = std::move(*d);
		out.ok = true;
		return out;
	}();
	return s;
}

// A mouth opening that changes from frame to frame.
ShapeVector frameShape(const ShapeVector &mean, int frame)
{
	ShapeVector s = mean;
	const double open = 8 * (1 + std::sin(0.3 * frame));
	for (int i = 4; i <= 12; ++i)
		s[2 * i + 1] += open * (1 - std::abs(i - 8) / 5.0);
	for (int i : { 55, 56, 57, 58, 59, 65, 66, 67 })
		s[2 * i + 1] += 0.9 * open;
	return s;
}

void BM_Displacements(benchmark::State &state)
{
	const Setup &s = setup();
	if (!s.ok) {
		state.SkipWithError("could not build the avatar");
		return;
	}
	const ShapeVector shape = frameShape(s.mean, 3);
	std::vector<float> u(3 * static_cast<size_t>(s.binding.numPoints()));
	for (auto _ : state) {
		s.binding.displacements(shape, u.data());
		benchmark::DoNotOptimize(u.data());
	}
}
BENCHMARK(BM_Displacements);

void BM_Deform(benchmark::State &state)
{
	const Setup &s = setup();
	if (!s.ok) {
		state.SkipWithError("could not build the avatar");
		return;
	}
	std::vector<std::vector<float>> us;
	for (int f = 0; f < 16; ++f) {
		us.emplace_back(3 * static_cast<size_t>(s.binding.numPoints()));
		s.binding.displacements(frameShape(s.mean, f), us.back().data());
	}
	std::vector<float> positions(3 * s.mesh.numVertices());
	size_t frame = 0;
	for (auto _ : state) {
		s.deformer.deform(us[frame++ % us.size()].data(), positions.data());
		benchmark::DoNotOptimize(positions.data());
		benchmark::ClobberMemory();
	}
	state.counters["face_vertices"] = static_cast<double>(s.faceVertices);
	state.counters["vertices"] = static_cast<double>(s.mesh.numVertices());
	state.counters["constrained"] = s.deformer.numConstrained();
}
BENCHMARK(BM_Deform)->Unit(benchmark::kMicrosecond);

void BM_Normals(benchmark::State &state)
{
	const Setup &s = setup();
	if (!s.ok) {
		state.SkipWithError("could not build the avatar");
		return;
	}
	std::vector<float> normals(3 * s.mesh.numVertices());
	const float *positions = &s.mesh.positions.data()->x;
	for (auto _ : state) {
		computeVertexNormals(positions, s.mesh.numVertices(), s.mesh.indices.data(),
		                     s.mesh.indices.size(), normals.data());
		benchmark::DoNotOptimize(normals.data());
	}
	state.counters["triangles"] = static_cast<double>(s.mesh.numTriangles());
}
BENCHMARK(BM_Normals)->Unit(benchmark::kMicrosecond);

void BM_CreateDeformer(benchmark::State &state)
{
	const Setup &s = setup();
	if (!s.ok) {
		state.SkipWithError("could not build the avatar");
		return;
	}
	for (auto _ : state) {
		Result<RbfDeformer> d = RbfDeformer::create(s.mesh, s.binding);
		benchmark::DoNotOptimize(d.ok());
	}
}
BENCHMARK(BM_CreateDeformer)->Unit(benchmark::kMillisecond)->Iterations(3);

} // namespace
} // namespace th

BENCHMARK_MAIN();
