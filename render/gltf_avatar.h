#pragma once

// glTF 2.0 avatars (.glb and .gltf), read and written with tinygltf; the
// talkinghead facts travel in the asset's extras (avatar_sidecar.h), or for a
// file without them in its sidecar.

#include <filesystem>

#include "platform/error.h"
#include "render/avatar_mesh.h"

namespace th {

// Reads a .glb or .gltf (told apart by the binary container's magic, not the
// name) without validating it: loadAvatarMesh() does that. External buffers
// of a .gltf are read as the project reads every input (regular files only,
// bounded in size), never through tinygltf's own file access.
Result<AvatarMesh> loadGltfAvatar(const std::filesystem::path &path);

} // namespace th
