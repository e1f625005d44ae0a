#include "render/avatar_mesh.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <unordered_map>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "platform/file.h"
#include "platform/json_limits.h"
#include "platform/log.h"
#include "platform/text_fields.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(AvatarMesh)

namespace {

constexpr uint64_t kMaxMeshFileBytes = uint64_t{ 512 } << 20;
constexpr uint64_t kMaxSidecarBytes = uint64_t{ 64 } << 20;
// More than any avatar needs by two orders of magnitude; a count above it is a
// corrupt file, refused before allocating.
constexpr size_t kMaxVertices = size_t{ 16 } << 20;
constexpr int kFactsVersion = 1;

Error corrupt(const std::string &source, const std::string &what)
{
	return { ErrorCode::Corrupt, source + ": " + what };
}

std::string lowerExtension(const fs::path &path)
{
	std::string ext = path.extension().string();
	std::transform(ext.begin(), ext.end(), ext.begin(),
	               [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
	return ext;
}

// --- The sidecar facts (asset extras or <file>.avatar.json) ---

nlohmann::json factsJson(const AvatarMesh &mesh)
{
	nlohmann::json faceVertices = nlohmann::json::array();
	for (size_t v = 0; v < mesh.face.size(); ++v)
		if (mesh.face[v])
			faceVertices.push_back(v);
	return { { "version", kFactsVersion },
		 { "point_scheme", mesh.pointScheme },
		 { "face_vertices", std::move(faceVertices) },
		 { "landmark_vertices", mesh.landmarkVertex } };
}

// Fills mesh.face, mesh.landmarkVertex and mesh.pointScheme from the facts object
// (the value of "talkinghead"). Vertex indices are checked against the mesh here;
// the rest (duplicates, constrained vertices outside the face) is validate()'s.
Status readFacts(const nlohmann::json &facts, const std::string &source, AvatarMesh &mesh)
{
	try {
		if (!facts.is_object())
			return corrupt(source, "the talkinghead facts are not a JSON object");
		if (!facts.contains("version") || !facts["version"].is_number_integer())
			return corrupt(source, "the talkinghead facts have no version");
		const int version = facts["version"].get<int>();
		if (version != kFactsVersion)
			return Error{ ErrorCode::Unsupported,
				      source + ": talkinghead facts version " +
				              std::to_string(version) + " (this build reads " +
				              std::to_string(kFactsVersion) + ")" };
		mesh.pointScheme = facts.value("point_scheme", std::string{});
		const size_t n = mesh.numVertices();
		const auto indexList = [&](const char *key, std::vector<int64_t> &out) -> Status {
			if (!facts.contains(key) || !facts[key].is_array())
				return corrupt(source,
				               std::string("the talkinghead facts have no \"") +
				                       key + "\" array");
			const nlohmann::json &a = facts[key];
			if (a.size() > n)
				return corrupt(source, std::string(key) + " has " +
				                               std::to_string(a.size()) +
				                               " entries for " + std::to_string(n) +
				                               " vertices");
			out.reserve(a.size());
			for (size_t i = 0; i < a.size(); ++i) {
				if (!a[i].is_number_integer())
					return corrupt(source, std::string(key) + "[" +
					                               std::to_string(i) +
					                               "] is not an integer");
				const int64_t v = a[i].get<int64_t>();
				if (v < 0 || static_cast<uint64_t>(v) >= n)
					return corrupt(source,
					               std::string(key) + "[" + std::to_string(i) +
					                       "] names vertex " +
					                       std::to_string(v) +
					                       " but the mesh has " +
					                       std::to_string(n) + " vertices");
				out.push_back(v);
			}
			return Status::success();
		};
		std::vector<int64_t> face, landmarks;
		if (Status s = indexList("face_vertices", face); !s)
			return s;
		if (Status s = indexList("landmark_vertices", landmarks); !s)
			return s;
		mesh.face.assign(n, 0);
		for (int64_t v : face)
			mesh.face[static_cast<size_t>(v)] = 1;
		mesh.landmarkVertex.assign(landmarks.begin(), landmarks.end());
	} catch (const nlohmann::json::exception &e) {
		return corrupt(source, std::string("bad talkinghead facts: ") + e.what());
	}
	return Status::success();
}

Status readSidecar(const fs::path &meshPath, AvatarMesh &mesh)
{
	fs::path sidecar = meshPath;
	sidecar += ".avatar.json";
	std::error_code ec;
	if (!fs::exists(sidecar, ec)) {
		fs::path alt = meshPath;
		alt.replace_extension(".avatar.json");
		if (!fs::exists(alt, ec))
			return Error{
				ErrorCode::NotFound,
				meshPath.string() +
				        ": no talkinghead facts (face and landmark vertices): "
				        "neither in the file nor in " +
				        sidecar.string() + " or " + alt.string()
			};
		sidecar = alt;
	}
	Result<std::string> text = readFile(sidecar, kMaxSidecarBytes);
	if (!text)
		return text.error();
	if (Status st = checkJsonDepth(*text, sidecar.string()); !st)
		return st.error();
	nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
	if (j.is_discarded())
		return corrupt(sidecar.string(), "not valid JSON");
	if (j.is_object() && j.contains("talkinghead"))
		j = j["talkinghead"];
	return readFacts(j, sidecar.string(), mesh);
}

// nlohmann::json -> tinygltf::Value, for the asset's extras.
tinygltf::Value toValue(const nlohmann::json &j)
{
	if (j.is_object()) {
		tinygltf::Value::Object o;
		for (auto it = j.begin(); it != j.end(); ++it)
			o.emplace(it.key(), toValue(it.value()));
		return tinygltf::Value(std::move(o));
	}
	if (j.is_array()) {
		tinygltf::Value::Array a;
		a.reserve(j.size());
		for (const nlohmann::json &e : j)
			a.push_back(toValue(e));
		return tinygltf::Value(std::move(a));
	}
	if (j.is_boolean())
		return tinygltf::Value(j.get<bool>());
	if (j.is_number_integer())
		return tinygltf::Value(j.get<int>());
	if (j.is_number())
		return tinygltf::Value(j.get<double>());
	if (j.is_string())
		return tinygltf::Value(j.get<std::string>());
	return {};
}

// --- glTF ---

// The glTF loader decodes images through a callback; an avatar's images are not
// ours to use (the face texture is dynamic, the rest has vertex colours), so skip
// decoding them.
bool skipImage(tinygltf::Image *, const int, std::string *, std::string *, int, int,
               const unsigned char *, int, void *)
{
	return true;
}

// An accessor's elements as raw bytes, bounds checked against its buffer.
struct AccessorView {
	const uint8_t *data = nullptr;
	size_t count = 0;
	size_t stride = 0;
	int componentType = 0;
	int numComponents = 0;
	bool normalized = false;
};

Result<AccessorView> accessorView(const tinygltf::Model &model, int index,
                                  const std::string &source, const std::string &what)
{
	if (index < 0 || static_cast<size_t>(index) >= model.accessors.size())
		return corrupt(source, what + " names accessor " + std::to_string(index) + " of " +
		                               std::to_string(model.accessors.size()));
	const tinygltf::Accessor &acc = model.accessors[static_cast<size_t>(index)];
	if (acc.sparse.isSparse)
		return Error{ ErrorCode::Unsupported,
			      source + ": " + what + " is a sparse accessor (not supported)" };
	if (acc.bufferView < 0 || static_cast<size_t>(acc.bufferView) >= model.bufferViews.size())
		return corrupt(source, what + " has no buffer view");
	const tinygltf::BufferView &bv = model.bufferViews[static_cast<size_t>(acc.bufferView)];
	if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= model.buffers.size())
		return corrupt(source, what + "'s buffer view names no buffer");
	const tinygltf::Buffer &buf = model.buffers[static_cast<size_t>(bv.buffer)];
	const int compSize =
	        tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(acc.componentType));
	const int numComp = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(acc.type));
	if (compSize <= 0 || numComp <= 0)
		return corrupt(source, what + " has an unknown component type or type");
	const size_t elem = static_cast<size_t>(compSize) * static_cast<size_t>(numComp);
	const size_t stride = bv.byteStride ? bv.byteStride : elem;
	if (stride < elem)
		return corrupt(source, what + "'s byte stride is smaller than its element");
	// Every sum and product below is bounded first: the counts and offsets come
	// from the file, and a count near 2^62 would wrap an unchecked end offset.
	if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset)
		return corrupt(source, what + "'s buffer view runs past the end of its buffer");
	if (acc.byteOffset > bv.byteLength)
		return corrupt(source, what + " starts past the end of its buffer view");
	const size_t room = bv.byteLength - acc.byteOffset;
	if (acc.count > 0 && (room < elem || (acc.count - 1) > (room - elem) / stride))
		return corrupt(source, what + " runs past the end of its buffer");
	AccessorView v;
	v.data = buf.data.data() + bv.byteOffset + acc.byteOffset;
	v.count = acc.count;
	v.stride = stride;
	v.componentType = acc.componentType;
	v.numComponents = numComp;
	v.normalized = acc.normalized;
	return v;
}

template <typename T>
T loadUnaligned(const uint8_t *p)
{
	T value;
	std::memcpy(&value, p, sizeof(T));
	return value;
}

// Component k of element i as a float: float as is, normalised integers mapped to
// [0, 1] (unsigned) as the glTF specification defines.
float component(const AccessorView &v, size_t i, int k)
{
	const uint8_t *p = v.data + i * v.stride;
	switch (v.componentType) {
	case TINYGLTF_COMPONENT_TYPE_FLOAT:
		return loadUnaligned<float>(p + 4 * k);
	case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
		return static_cast<float>(p[k]) / 255.0f;
	case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
		return static_cast<float>(loadUnaligned<uint16_t>(p + 2 * k)) / 65535.0f;
	default:
		return 0.0f; // excluded by the callers' type checks
	}
}

Status readVec3Float(const tinygltf::Model &model, int index, const std::string &source,
                     const std::string &what, size_t expectCount, std::vector<glm::vec3> &out)
{
	Result<AccessorView> v = accessorView(model, index, source, what);
	if (!v)
		return v.error();
	if (v->componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || v->numComponents != 3)
		return corrupt(source, what + " is not a float VEC3 accessor");
	if (v->count != expectCount)
		return corrupt(source, what + " has " + std::to_string(v->count) +
		                               " elements for " + std::to_string(expectCount) +
		                               " vertices");
	for (size_t i = 0; i < v->count; ++i)
		out.emplace_back(component(*v, i, 0), component(*v, i, 1), component(*v, i, 2));
	return Status::success();
}

Status readColours(const tinygltf::Model &model, int index, const std::string &source,
                   const std::string &what, size_t expectCount, std::vector<glm::vec4> &out)
{
	Result<AccessorView> v = accessorView(model, index, source, what);
	if (!v)
		return v.error();
	const bool typeOk =
	        v->componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
	        (v->normalized && (v->componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
	                           v->componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT));
	if (!typeOk || (v->numComponents != 3 && v->numComponents != 4))
		return corrupt(source, what + " is not a float or normalised unsigned byte/short "
		                              "VEC3 or VEC4 accessor");
	if (v->count != expectCount)
		return corrupt(source, what + " has " + std::to_string(v->count) +
		                               " elements for " + std::to_string(expectCount) +
		                               " vertices");
	for (size_t i = 0; i < v->count; ++i)
		out.emplace_back(component(*v, i, 0), component(*v, i, 1), component(*v, i, 2),
		                 v->numComponents == 4 ? component(*v, i, 3) : 1.0f);
	return Status::success();
}

Status readIndices(const tinygltf::Model &model, int index, const std::string &source,
                   const std::string &what, uint32_t base, std::vector<uint32_t> &out)
{
	Result<AccessorView> v = accessorView(model, index, source, what);
	if (!v)
		return v.error();
	if (v->numComponents != 1)
		return corrupt(source, what + " is not a SCALAR accessor");
	for (size_t i = 0; i < v->count; ++i) {
		const uint8_t *p = v->data + i * v->stride;
		uint32_t idx = 0;
		switch (v->componentType) {
		case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
			idx = *p;
			break;
		case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
			idx = loadUnaligned<uint16_t>(p);
			break;
		case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
			idx = loadUnaligned<uint32_t>(p);
			break;
		default:
			return corrupt(source, what + " has a component type indices cannot have");
		}
		out.push_back(base + idx);
	}
	return Status::success();
}

// The JSON of a glTF file: all of a .gltf, the first chunk of a .glb (header of
// 12 bytes, then chunk length and type). A malformed container yields what
// there is, and tinygltf reports the fault.
std::string_view gltfJson(std::string_view bytes, bool binary)
{
	if (!binary)
		return bytes;
	if (bytes.size() < 20)
		return {};
	uint32_t length = 0;
	std::memcpy(&length, bytes.data() + 12, 4);
	return bytes.substr(20, std::min<size_t>(length, bytes.size() - 20));
}

Result<AvatarMesh> loadGltf(const fs::path &path)
{
	const std::string source = path.string();
	Result<std::string> bytes = readFile(path, kMaxMeshFileBytes);
	if (!bytes)
		return bytes.error();
	if (bytes->size() > std::numeric_limits<unsigned int>::max())
		return corrupt(source, "too large for a glTF file");

	const bool binary = bytes->size() >= 4 && bytes->compare(0, 4, "glTF") == 0;
	if (Status st = checkJsonDepth(gltfJson(*bytes, binary), source); !st)
		return st.error();

	tinygltf::TinyGLTF loader;
	loader.SetImageLoader(skipImage, nullptr);
	loader.SetStoreOriginalJSONForExtrasAndExtensions(true);
	tinygltf::Model model;
	std::string err, warn;
	const std::string baseDir = path.parent_path().string();
	const auto length = static_cast<unsigned int>(bytes->size());
	const bool ok = binary ? loader.LoadBinaryFromMemory(
	                                 &model, &err, &warn,
	                                 reinterpret_cast<const unsigned char *>(bytes->data()),
	                                 length, baseDir)
	                       : loader.LoadASCIIFromString(&model, &err, &warn, bytes->data(),
	                                                    length, baseDir);
	if (!ok)
		return corrupt(source, "not a valid glTF file: " + (err.empty() ? warn : err));
	if (!warn.empty())
		TH_LOG(AvatarMesh, Debug) << source << ": " << warn;

	AvatarMesh mesh;
	// Attributes present on every primitive are kept; one missing on some
	// primitives is dropped for all (normals are then recomputed, colours grey).
	bool allNormals = true, allColours = true, anyColours = false;
	for (const tinygltf::Mesh &m : model.meshes)
		for (const tinygltf::Primitive &p : m.primitives) {
			allNormals = allNormals && p.attributes.count("NORMAL");
			allColours = allColours && p.attributes.count("COLOR_0");
			anyColours = anyColours || p.attributes.count("COLOR_0");
		}
	if (anyColours && !allColours)
		TH_LOG(AvatarMesh, Warning)
		        << source << ": COLOR_0 on some primitives only; using grey for all";

	for (size_t mi = 0; mi < model.meshes.size(); ++mi) {
		const tinygltf::Mesh &m = model.meshes[mi];
		for (size_t pi = 0; pi < m.primitives.size(); ++pi) {
			const tinygltf::Primitive &p = m.primitives[pi];
			const std::string what =
			        "mesh " + std::to_string(mi) + " primitive " + std::to_string(pi);
			if (p.mode != -1 && p.mode != TINYGLTF_MODE_TRIANGLES)
				return Error{ ErrorCode::Unsupported,
					      source + ": " + what + " has mode " +
					              std::to_string(p.mode) +
					              " (only triangles are supported)" };
			auto pos = p.attributes.find("POSITION");
			if (pos == p.attributes.end())
				return corrupt(source, what + " has no POSITION");
			const size_t base = mesh.positions.size();
			Result<AccessorView> pv =
			        accessorView(model, pos->second, source, what + " POSITION");
			if (!pv)
				return pv.error();
			if (base + pv->count > kMaxVertices)
				return corrupt(source, "more than " + std::to_string(kMaxVertices) +
				                               " vertices");
			if (Status s = readVec3Float(model, pos->second, source, what + " POSITION",
			                             pv->count, mesh.positions);
			    !s)
				return s.error();
			if (allNormals)
				if (Status s = readVec3Float(model, p.attributes.at("NORMAL"),
				                             source, what + " NORMAL", pv->count,
				                             mesh.normals);
				    !s)
					return s.error();
			if (allColours)
				if (Status s =
				            readColours(model, p.attributes.at("COLOR_0"), source,
				                        what + " COLOR_0", pv->count, mesh.colours);
				    !s)
					return s.error();
			if (p.indices >= 0) {
				if (Status s =
				            readIndices(model, p.indices, source, what + " indices",
				                        static_cast<uint32_t>(base), mesh.indices);
				    !s)
					return s.error();
			} else {
				// Non-indexed triangles: every three vertices in order.
				for (size_t i = 0; i < pv->count; ++i)
					mesh.indices.push_back(static_cast<uint32_t>(base + i));
			}
		}
	}
	if (mesh.positions.empty())
		return corrupt(source, "the glTF file has no mesh vertices");

	if (!model.asset.extras_json_string.empty()) {
		nlohmann::json extras =
		        nlohmann::json::parse(model.asset.extras_json_string, nullptr, false);
		if (!extras.is_discarded() && extras.is_object() &&
		    extras.contains("talkinghead")) {
			if (Status s = readFacts(extras["talkinghead"], source, mesh); !s)
				return s.error();
			return mesh;
		}
	}
	if (Status s = readSidecar(path, mesh); !s)
		return s.error();
	return mesh;
}

// --- Wavefront OBJ ---

// Read by hand: Debian has no OBJ reader worth a dependency (tinyobjloader is not
// packaged as a library we link here, assimp is a large dependency for two line
// types), and an avatar needs only "v" and "f". Texture coordinates and normals
// indexed per corner ("v/t/n") are skipped: the sidecar's vertex indices count
// "v" lines, and per-corner attributes would need the vertices split.
Result<AvatarMesh> loadObj(const fs::path &path)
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
			if (mesh.positions.size() >= kMaxVertices)
				return corrupt(source, "more than " + std::to_string(kMaxVertices) +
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
		return corrupt(source, "the OBJ file has no vertices");
	if (!colours)
		mesh.colours.clear();
	if (Status s = readSidecar(path, mesh); !s)
		return s.error();
	return mesh;
}

template <typename T>
void appendBytes(std::vector<unsigned char> &buffer, const T *data, size_t count)
{
	const auto *p = reinterpret_cast<const unsigned char *>(data);
	buffer.insert(buffer.end(), p, p + count * sizeof(T));
}

} // namespace

Status AvatarMesh::validate(const std::string &source) const
{
	const size_t n = numVertices();
	const auto bad = [&](const std::string &what) { return corrupt(source, what); };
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
		mesh = loadGltf(path);
	else if (ext == ".obj")
		mesh = loadObj(path);
	else
		return Error{ ErrorCode::Unsupported,
			      path.string() + ": not an avatar mesh file (.glb, .gltf or .obj)" };
	if (!mesh)
		return mesh.error();
	if (Status s = mesh->validate(path.string()); !s)
		return s.error();
	return mesh;
}

Status saveAvatarGlb(const AvatarMesh &mesh, const fs::path &path)
{
	if (Status s = mesh.validate(path.string()); !s)
		return s;

	tinygltf::Model model;
	model.asset.version = "2.0";
	model.asset.generator = "talkinghead";
	tinygltf::Value::Object extras;
	extras.emplace("talkinghead", toValue(factsJson(mesh)));
	model.asset.extras = tinygltf::Value(std::move(extras));

	tinygltf::Buffer buffer;
	tinygltf::Primitive prim;
	prim.mode = TINYGLTF_MODE_TRIANGLES;
	// Each attribute in its own tightly packed view; every element is a multiple
	// of 4 bytes, so each view starts aligned.
	const auto addView = [&](const void *data, size_t bytes, int target) {
		tinygltf::BufferView view;
		view.buffer = 0;
		view.byteOffset = buffer.data.size();
		view.byteLength = bytes;
		view.target = target;
		appendBytes(buffer.data, static_cast<const unsigned char *>(data), bytes);
		model.bufferViews.push_back(view);
		return static_cast<int>(model.bufferViews.size() - 1);
	};
	const auto addAccessor = [&](int view, int componentType, int type, size_t count) {
		tinygltf::Accessor acc;
		acc.bufferView = view;
		acc.componentType = componentType;
		acc.type = type;
		acc.count = count;
		model.accessors.push_back(acc);
		return static_cast<int>(model.accessors.size() - 1);
	};
	const size_t n = mesh.numVertices();
	{
		const int view = addView(mesh.positions.data(), n * sizeof(glm::vec3),
		                         TINYGLTF_TARGET_ARRAY_BUFFER);
		const int acc =
		        addAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
		// POSITION must carry its bounds (glTF 2.0, 3.6.2.4).
		glm::vec3 lo = mesh.positions[0], hi = mesh.positions[0];
		for (const glm::vec3 &p : mesh.positions) {
			lo = glm::min(lo, p);
			hi = glm::max(hi, p);
		}
		model.accessors[static_cast<size_t>(acc)].minValues = { lo.x, lo.y, lo.z };
		model.accessors[static_cast<size_t>(acc)].maxValues = { hi.x, hi.y, hi.z };
		prim.attributes["POSITION"] = acc;
	}
	if (!mesh.normals.empty()) {
		const int view = addView(mesh.normals.data(), n * sizeof(glm::vec3),
		                         TINYGLTF_TARGET_ARRAY_BUFFER);
		prim.attributes["NORMAL"] =
		        addAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
	}
	if (!mesh.colours.empty()) {
		const int view = addView(mesh.colours.data(), n * sizeof(glm::vec4),
		                         TINYGLTF_TARGET_ARRAY_BUFFER);
		prim.attributes["COLOR_0"] =
		        addAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, n);
	}
	{
		const int view =
		        addView(mesh.indices.data(), mesh.indices.size() * sizeof(uint32_t),
		                TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
		prim.indices = addAccessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
		                           TINYGLTF_TYPE_SCALAR, mesh.indices.size());
	}
	model.buffers.push_back(std::move(buffer));
	tinygltf::Mesh m;
	m.name = "avatar";
	m.primitives.push_back(std::move(prim));
	model.meshes.push_back(std::move(m));
	tinygltf::Node node;
	node.mesh = 0;
	model.nodes.push_back(node);
	tinygltf::Scene scene;
	scene.nodes.push_back(0);
	model.scenes.push_back(scene);
	model.defaultScene = 0;

	std::ostringstream out;
	tinygltf::TinyGLTF writer;
	if (!writer.WriteGltfSceneToStream(&model, out, false, true))
		return Error{ ErrorCode::Internal,
			      path.string() + ": tinygltf could not write the mesh" };
	return writeFileAtomic(path, out.str());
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
