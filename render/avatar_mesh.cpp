#include "render/avatar_mesh.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <unordered_map>

#include "render/avatar_sidecar.h"
#include "render/gltf_avatar.h"
#include "render/obj_avatar.h"

namespace th {

namespace {

std::string lowerExtension(const fs::path &path)
{
	std::string ext = path.extension().string();
	std::transform(ext.begin(), ext.end(), ext.begin(),
	               [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
	return ext;
}

} // namespace

Status AvatarMesh::validate(const std::string &source) const
{
	const size_t n = numVertices();
	const auto bad = [&](const std::string &what) { return meshFault(source, what); };
	if (n == 0)
		return bad("the mesh has no vertices");
	if (!normals.empty() && normals.size() != n)
		return bad("the normals array has " + std::to_string(normals.size()) +
		           " entries for " + std::to_string(n) + " vertices");
	if (!colours.empty() && colours.size() != n)
		return bad("the colours array has " + std::to_string(colours.size()) +
		           " entries for " + std::to_string(n) + " vertices");
	if (face.size() != n)
		return bad("the face array has " + std::to_string(face.size()) + " entries for " +
		           std::to_string(n) + " vertices");
	for (size_t v = 0; v < n; ++v)
		if (!std::isfinite(positions[v].x) || !std::isfinite(positions[v].y) ||
		    !std::isfinite(positions[v].z))
			return bad("vertex " + std::to_string(v) + " has a non-finite position");
	if (indices.empty())
		return bad("the mesh has no triangles");
	if (indices.size() % 3 != 0)
		return bad(std::to_string(indices.size()) +
		           " triangle indices is not a multiple of 3");
	for (size_t i = 0; i < indices.size(); ++i)
		if (indices[i] >= n)
			return bad("triangle " + std::to_string(i / 3) + " names vertex " +
			           std::to_string(indices[i]) + " but the mesh has " +
			           std::to_string(n) + " vertices");
	if (landmarkVertex.empty())
		return bad("no landmark vertices (the correspondence is empty)");
	std::unordered_map<int32_t, size_t> seen;
	for (size_t i = 0; i < landmarkVertex.size(); ++i) {
		const int32_t v = landmarkVertex[i];
		if (v < 0 || static_cast<size_t>(v) >= n)
			return bad("landmark " + std::to_string(i) + " names vertex " +
			           std::to_string(v) + " but the mesh has " + std::to_string(n) +
			           " vertices");
		if (!face[static_cast<size_t>(v)])
			return bad("landmark " + std::to_string(i) + " constrains vertex " +
			           std::to_string(v) + ", which is not a face vertex");
		auto [it, inserted] = seen.emplace(v, i);
		if (!inserted)
			return bad("landmarks " + std::to_string(it->second) + " and " +
			           std::to_string(i) + " both constrain vertex " +
			           std::to_string(v));
	}
	return Status::success();
}

Result<AvatarMesh> loadAvatarMesh(const fs::path &path)
{
	const std::string ext = lowerExtension(path);
	Result<AvatarMesh> mesh = Error{ ErrorCode::Internal, "" };
	if (ext == ".glb" || ext == ".gltf")
		mesh = loadGltfAvatar(path);
	else if (ext == ".obj")
		mesh = loadObjAvatar(path);
	else
		return Error{ ErrorCode::Unsupported,
			      path.string() + ": not an avatar mesh file (.glb, .gltf or .obj)" };
	if (!mesh)
		return mesh.error();
	if (Status s = mesh->validate(path.string()); !s)
		return s.error();
	return mesh;
}

void computeVertexNormals(const float *positions, size_t numVertices, const uint32_t *indices,
                          size_t numIndices, float *normals)
{
	std::fill(normals, normals + 3 * numVertices, 0.0f);
	for (size_t t = 0; t + 2 < numIndices; t += 3) {
		const uint32_t i0 = indices[t], i1 = indices[t + 1], i2 = indices[t + 2];
		const glm::vec3 p0(positions[3 * i0], positions[3 * i0 + 1], positions[3 * i0 + 2]);
		const glm::vec3 p1(positions[3 * i1], positions[3 * i1 + 1], positions[3 * i1 + 2]);
		const glm::vec3 p2(positions[3 * i2], positions[3 * i2 + 1], positions[3 * i2 + 2]);
		// The cross product's length is twice the area: area weighting for free.
		const glm::vec3 c = glm::cross(p1 - p0, p2 - p0);
		for (uint32_t i : { i0, i1, i2 }) {
			normals[3 * i] += c.x;
			normals[3 * i + 1] += c.y;
			normals[3 * i + 2] += c.z;
		}
	}
	for (size_t v = 0; v < numVertices; ++v) {
		float *nv = normals + 3 * v;
		const float len = std::sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
		if (len > 0.0f) {
			nv[0] /= len;
			nv[1] /= len;
			nv[2] /= len;
		} else {
			nv[0] = 0.0f;
			nv[1] = 0.0f;
			nv[2] = 1.0f;
		}
	}
}

std::vector<glm::vec3> computeVertexNormals(const AvatarMesh &mesh)
{
	static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "glm::vec3 must be packed");
	std::vector<glm::vec3> normals(mesh.numVertices());
	if (normals.empty())
		return normals;
	computeVertexNormals(&mesh.positions.data()->x, mesh.numVertices(), mesh.indices.data(),
	                     mesh.indices.size(), &normals.data()->x);
	return normals;
}

} // namespace th
