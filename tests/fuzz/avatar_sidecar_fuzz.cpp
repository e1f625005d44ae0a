// The `<mesh>.avatar.json` sidecar, read for a fixed OBJ mesh of 8 vertices and
// 12 triangles (a cube) and validated with it.

#include <cstdint>

#include "fuzz_input.h"
#include "mesh_fixture_dir.h"
#include "render/avatar_mesh.h"

namespace {

const char kCube[] = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                     "f 1 2 3\nf 1 3 4\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
                     "f 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	// Here the input is the sidecar and the mesh is the fixed companion.
	static th::fuzz::MeshFixtureDir dir("mesh.avatar.json", { { "mesh.obj", kCube } });
	th::fuzz::inputFile().write(data, size);
	(void)th::loadAvatarMesh(dir.meshPath().parent_path() / "mesh.obj");
	return 0;
}
