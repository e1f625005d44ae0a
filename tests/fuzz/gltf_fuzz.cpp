// An avatar as glTF (.gltf JSON or .glb, told apart by the container's magic),
// read and validated as `avatar`, `render` and `live --avatar` read it. A sidecar
// beside it supplies the talkinghead facts when the file's extras have none.

#include <cstdint>

#include "fuzz_input.h"
#include "mesh_fixture_dir.h"
#include "render/avatar_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static th::fuzz::MeshFixtureDir dir(
	        "mesh.gltf", { { "mesh.gltf.avatar.json", th::fuzz::kTriangleFacts } });
	th::fuzz::inputFile().write(data, size);
	(void)th::loadAvatarMesh(dir.meshPath());
	return 0;
}
