// An avatar as Wavefront OBJ with its sidecar, read and validated.

#include <cstdint>

#include "fuzz_input.h"
#include "mesh_fixture_dir.h"
#include "render/avatar_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static th::fuzz::MeshFixtureDir dir(
	        "mesh.obj", { { "mesh.obj.avatar.json", th::fuzz::kTriangleFacts } });
	th::fuzz::inputFile().write(data, size);
	(void)th::loadAvatarMesh(dir.meshPath());
	return 0;
}
