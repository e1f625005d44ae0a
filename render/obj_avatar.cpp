#include "render/obj_avatar.h"

#include "platform/file.h"
#include "platform/text_fields.h"
#include "render/avatar_sidecar.h"

namespace th {

// Read by hand: Debian has no OBJ reader worth a dependency (tinyobjloader is not
// packaged as a library we link here, assimp is a large dependency for two line
// types), and an avatar needs only "v" and "f". Texture coordinates and normals
// indexed per corner ("v/t/n") are skipped: the sidecar's vertex indices count
// "v" lines, and per-corner attributes would need the vertices split.
Result<AvatarMesh> loadObjAvatar(const fs::path &path)
{
	const std::string source = path.string();
	Result<std::string> text = readFile(path, kMaxMeshFileBytes);
	if (!text)
		return text.error();
	AvatarMesh mesh;
	bool colours = true; // "v x y z r g b", the common vertex-colour extension
	LineCursor cursor(*text);
	std::string_view line;
	std::vector<std::string_view> fields;
	std::vector<uint32_t> polygon;
	const auto where = [&] { return source + ":" + std::to_string(cursor.lineNumber()); };
	while (cursor.next(line)) {
		splitWhitespace(line, fields);
		if (fields.empty() || fields[0].front() == '#')
			continue;
		if (fields[0] == "v") {
			if (fields.size() != 4 && fields.size() != 5 && fields.size() != 7)
				return Error{ ErrorCode::Corrupt,
					      where() +
					              ": a vertex needs x y z [w] or x y z r g b" };
			double c[6] = { 0, 0, 0, 1, 1, 1 };
			for (size_t k = 1; k < fields.size(); ++k)
				if (!parseDouble(fields[k], c[k - 1]))
					return Error{ ErrorCode::Corrupt,
						      where() + ": bad number \"" +
						              std::string(fields[k]) + "\"" };
			if (mesh.positions.size() >= kMaxMeshVertices)
				return meshFault(source, "more than " +
				                                 std::to_string(kMaxMeshVertices) +
				                                 " vertices");
			mesh.positions.emplace_back(c[0], c[1], c[2]);
			colours = colours && fields.size() == 7;
			if (colours)
				mesh.colours.emplace_back(c[3], c[4], c[5], 1.0);
		} else if (fields[0] == "f") {
			if (fields.size() < 4)
				return Error{ ErrorCode::Corrupt,
					      where() + ": a face needs at least 3 vertices" };
			polygon.clear();
			for (size_t k = 1; k < fields.size(); ++k) {
				std::string_view f = fields[k];
				// "v", "v/t", "v/t/n" or "v//n": the position index comes first.
				f = f.substr(0, f.find('/'));
				int64_t idx = 0;
				if (!parseInt64(f, idx) || idx == 0)
					return Error{ ErrorCode::Corrupt,
						      where() + ": bad vertex reference \"" +
						              std::string(fields[k]) + "\"" };
				// 1-based, or negative: relative to the vertices read so far.
				const int64_t n = static_cast<int64_t>(mesh.positions.size());
				const int64_t v = idx > 0 ? idx - 1 : n + idx;
				if (v < 0 || v >= n)
					return Error{ ErrorCode::Corrupt,
						      where() + ": the face names vertex " +
						              std::to_string(idx) + " of " +
						              std::to_string(n) };
				polygon.push_back(static_cast<uint32_t>(v));
			}
			// A polygon as a fan about its first vertex (exact for the convex
			// quads and polygons mesh tools write).
			for (size_t k = 1; k + 1 < polygon.size(); ++k) {
				mesh.indices.push_back(polygon[0]);
				mesh.indices.push_back(polygon[k]);
				mesh.indices.push_back(polygon[k + 1]);
			}
		}
		// vt, vn, o, g, s, usemtl, mtllib, l, p: nothing an avatar needs.
	}
	if (mesh.positions.empty())
		return meshFault(source, "the OBJ file has no vertices");
	if (!colours)
		mesh.colours.clear();
	if (Status s = readAvatarSidecar(path, mesh); !s)
		return s.error();
	return mesh;
}

} // namespace th
