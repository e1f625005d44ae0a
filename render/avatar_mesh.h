#pragma once

// The avatar of Section 5.1: a dense 3D mesh, the part of it that is face
// (deformed by the shape model and textured with the shape-normalised
// appearance image) and the correspondence from each shape-model landmark to
// the mesh vertex it constrains. The rest of the mesh (head, neck, shoulders,
// Figure 4) is never moved and keeps a static material.
//
// Files: glTF 2.0 (.glb or .gltf, read and written with tinygltf) or Wavefront
// OBJ (read only). The two sidecar facts travel inside a glTF file as the
// asset's extras, `"talkinghead": {"version": 1, "point_scheme": "ibug68",
// "face_vertices": [...], "landmark_vertices": [...]}`; for an OBJ file, or a
// glTF file without them, in `<file>.avatar.json` beside it with the same
// object. Vertex indices count the mesh's vertices in file order (a glTF
// file's primitives concatenated in the order they appear).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "platform/error.h"

namespace th {

namespace fs = std::filesystem;

struct AvatarMesh {
	// p^(0) of Eq. (4): the mesh in its default position, adapted to the mean
	// shape. Mesh units, right-handed, y up, the face looking down +z.
	std::vector<glm::vec3> positions;
	// Per-vertex normals of the rest pose; empty: computed from the triangles.
	std::vector<glm::vec3> normals;
	// The static material of the parts that are not face: RGBA in [0, 1] per
	// vertex (empty: a uniform grey).
	std::vector<glm::vec4> colours;
	// Triangles, three vertex indices each.
	std::vector<uint32_t> indices;
	// 1 for a face vertex, 0 for the rest; one entry per vertex.
	std::vector<uint8_t> face;
	// Landmark i of the shape model constrains vertex landmarkVertex[i].
	std::vector<int32_t> landmarkVertex;
	// The landmark markup the correspondence is for ("ibug68"; may be empty).
	std::string pointScheme;

	size_t numVertices() const { return positions.size(); }
	size_t numTriangles() const { return indices.size() / 3; }

	// Checks the mesh is consistent: the per-vertex arrays have one entry per
	// vertex, indices come in threes and name existing vertices, every
	// constrained vertex exists, is a face vertex and is named once. The error
	// names `source` (the file the mesh came from) and the first fault.
	Status validate(const std::string &source) const;
};

// Reads a .glb, .gltf or .obj avatar with its sidecar facts and validates it.
// The sidecar file is looked for as `<file>.avatar.json` ("head.obj.avatar.json")
// and then with the extension replaced ("head.avatar.json"). glTF node transforms
// are ignored (every mesh is taken as it is stored, each once, in the order of the
// file's meshes array); our files have none, and the face must stay in the frame
// the sidecar indices and the binding were made for.
Result<AvatarMesh> loadAvatarMesh(const fs::path &path);

// Writes a binary glTF (.glb) with the sidecar facts in the asset's extras,
// through a temporary file renamed into place.
Status saveAvatarGlb(const AvatarMesh &mesh, const fs::path &path);

// Area-weighted vertex normals of a triangle mesh: `positions` and `normals` hold
// numVertices x 3 floats, `indices` numIndices (a multiple of 3) vertex indices.
// Allocates nothing, so a renderer may call it per frame on deformed positions; a
// vertex on no triangle (or only degenerate ones) gets (0, 0, 1).
void computeVertexNormals(const float *positions, size_t numVertices, const uint32_t *indices,
                          size_t numIndices, float *normals);
// The same for a mesh's rest positions.
std::vector<glm::vec3> computeVertexNormals(const AvatarMesh &mesh);

} // namespace th
