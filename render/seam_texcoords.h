#pragma once

// Texture coordinates for every vertex of the avatar mesh. Face vertices
// sample the shape-normalised image where the model binding put them; a vertex
// that is not face but shares a triangle with face vertices takes the mean of
// theirs, so that the seam triangles sample the face's edge (and the face flag,
// interpolated across them, blends texture into material) rather than
// wherever the vertex's own unused coordinate points. Other vertices get (0, 0).

#include <vector>

#include <glm/glm.hpp>

#include "render/avatar_mesh.h"

namespace th {

// `faceTexcoords`: one per vertex (only the face vertices' are read).
std::vector<glm::vec2> seamTexcoords(const AvatarMesh &mesh,
                                     const std::vector<glm::vec2> &faceTexcoords);

} // namespace th
