#pragma once

// The two facts an avatar mesh carries besides its geometry (avatar_mesh.h):
// which vertices are face and which vertex each landmark constrains, as the
// "talkinghead" object of a glTF asset's extras or of a `<file>.avatar.json`
// sidecar. Shared by the glTF and OBJ readers.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "platform/error.h"
#include "render/avatar_mesh.h"

namespace th {

namespace fs = std::filesystem;

// A mesh file larger than this is refused before it is read.
inline constexpr uint64_t kMaxMeshFileBytes = uint64_t{ 512 } << 20;
// More than any avatar needs by two orders of magnitude; a count above it is a
// corrupt file, refused before allocating.
inline constexpr size_t kMaxMeshVertices = size_t{ 16 } << 20;

// A Corrupt error naming `source`.
Error meshFault(const std::string &source, const std::string &what);

// The facts object of `mesh`.
nlohmann::json avatarFactsJson(const AvatarMesh &mesh);

// Fills mesh.face, mesh.landmarkVertex and mesh.pointScheme from the facts object
// (the value of "talkinghead"). Vertex indices are checked against the mesh here;
// the rest (duplicates, constrained vertices outside the face) is validate()'s.
Status readAvatarFacts(const nlohmann::json &facts, const std::string &source, AvatarMesh &mesh);

// Reads the facts from the sidecar of `meshPath`: `<file>.avatar.json`, or the
// file with its extension replaced by `.avatar.json`.
Status readAvatarSidecar(const fs::path &meshPath, AvatarMesh &mesh);

} // namespace th
