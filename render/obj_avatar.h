#pragma once

// Wavefront OBJ avatars (read only): "v" lines (with the common "v x y z r g b"
// vertex colours) and "f" lines; the talkinghead facts come from the sidecar.

#include <filesystem>

#include "platform/error.h"
#include "render/avatar_mesh.h"

namespace th {

// Reads an OBJ file and its sidecar without validating the mesh:
// loadAvatarMesh() does that.
Result<AvatarMesh> loadObjAvatar(const std::filesystem::path &path);

} // namespace th
