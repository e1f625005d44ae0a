#include "render/gltf_avatar.h"

#include <cstring>
#include <limits>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "platform/file.h"
#include "platform/json_limits.h"
#include "platform/log.h"
#include "render/avatar_sidecar.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(GltfAvatar)

namespace {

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

template <typename T>
void appendBytes(std::vector<unsigned char> &buffer, const T *data, size_t count)
{
	const auto *p = reinterpret_cast<const unsigned char *>(data);
	buffer.insert(buffer.end(), p, p + count * sizeof(T));
}

// The glTF loader decodes images through a callback; an avatar's images are not
// ours to use (the face texture is dynamic, the rest has vertex colours), so skip
// decoding them.
bool skipImage(tinygltf::Image *, const int, std::string *, std::string *, int, int,
               const unsigned char *, int, void *)
{
	return true;
}

// tinygltf's own file access (for a .gltf's external buffers and images) opens
// with std::ifstream: a FIFO named by a URI blocks it forever and nothing bounds
// the size read. These read as every other input is read.
bool gltfFileExists(const std::string &path, void *)
{
	return static_cast<bool>(checkInputFile(path));
}

std::string gltfExpandPath(const std::string &path, void *)
{
	return path;
}

bool gltfReadFile(std::vector<unsigned char> *out, std::string *err, const std::string &path,
                  void *)
{
	Result<std::string> bytes = readFile(path, kMaxMeshFileBytes);
	if (!bytes) {
		if (err)
			*err += bytes.error().message() + "\n";
		return false;
	}
	out->assign(bytes->begin(), bytes->end());
	return true;
}

bool gltfWriteFile(std::string *err, const std::string &path, const std::vector<unsigned char> &,
                   void *)
{
	if (err)
		*err += path + ": the glTF reader writes no files\n";
	return false;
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
		return meshFault(source, what + " names accessor " + std::to_string(index) +
		                                 " of " + std::to_string(model.accessors.size()));
	const tinygltf::Accessor &acc = model.accessors[static_cast<size_t>(index)];
	if (acc.sparse.isSparse)
		return Error{ ErrorCode::Unsupported,
			      source + ": " + what + " is a sparse accessor (not supported)" };
	if (acc.bufferView < 0 || static_cast<size_t>(acc.bufferView) >= model.bufferViews.size())
		return meshFault(source, what + " has no buffer view");
	const tinygltf::BufferView &bv = model.bufferViews[static_cast<size_t>(acc.bufferView)];
	if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= model.buffers.size())
		return meshFault(source, what + "'s buffer view names no buffer");
	const tinygltf::Buffer &buf = model.buffers[static_cast<size_t>(bv.buffer)];
	const int compSize =
	        tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(acc.componentType));
	const int numComp = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(acc.type));
	if (compSize <= 0 || numComp <= 0)
		return meshFault(source, what + " has an unknown component type or type");
	const size_t elem = static_cast<size_t>(compSize) * static_cast<size_t>(numComp);
	const size_t stride = bv.byteStride ? bv.byteStride : elem;
	if (stride < elem)
		return meshFault(source, what + "'s byte stride is smaller than its element");
	// Every sum and product below is bounded first: the counts and offsets come
	// from the file, and a count near 2^62 would wrap an unchecked end offset.
	if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset)
		return meshFault(source, what + "'s buffer view runs past the end of its buffer");
	if (acc.byteOffset > bv.byteLength)
		return meshFault(source, what + " starts past the end of its buffer view");
	const size_t room = bv.byteLength - acc.byteOffset;
	if (acc.count > 0 && (room < elem || (acc.count - 1) > (room - elem) / stride))
		return meshFault(source, what + " runs past the end of its buffer");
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
		return meshFault(source, what + " is not a float VEC3 accessor");
	if (v->count != expectCount)
		return meshFault(source, what + " has " + std::to_string(v->count) +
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
		return meshFault(source, what + " is not a float or normalised unsigned byte/short "
		                                "VEC3 or VEC4 accessor");
	if (v->count != expectCount)
		return meshFault(source, what + " has " + std::to_string(v->count) +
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
		return meshFault(source, what + " is not a SCALAR accessor");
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
			return meshFault(source,
			                 what + " has a component type indices cannot have");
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

} // namespace

Result<AvatarMesh> loadGltfAvatar(const fs::path &path)
{
	const std::string source = path.string();
	Result<std::string> bytes = readFile(path, kMaxMeshFileBytes);
	if (!bytes)
		return bytes.error();
	if (bytes->size() > std::numeric_limits<unsigned int>::max())
		return meshFault(source, "too large for a glTF file");

	const bool binary = bytes->size() >= 4 && bytes->compare(0, 4, "glTF") == 0;
	if (Status st = checkJsonDepth(gltfJson(*bytes, binary), source); !st)
		return st.error();

	tinygltf::TinyGLTF loader;
	loader.SetImageLoader(skipImage, nullptr);
	loader.SetFsCallbacks(
	        { gltfFileExists, gltfExpandPath, gltfReadFile, gltfWriteFile, nullptr });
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
		return meshFault(source, "not a valid glTF file: " + (err.empty() ? warn : err));
	if (!warn.empty())
		TH_LOG(GltfAvatar, Debug) << source << ": " << warn;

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
		TH_LOG(GltfAvatar, Warning)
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
				return meshFault(source, what + " has no POSITION");
			const size_t base = mesh.positions.size();
			Result<AccessorView> pv =
			        accessorView(model, pos->second, source, what + " POSITION");
			if (!pv)
				return pv.error();
			if (base + pv->count > kMaxMeshVertices)
				return meshFault(source, "more than " +
				                                 std::to_string(kMaxMeshVertices) +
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
		return meshFault(source, "the glTF file has no mesh vertices");

	if (!model.asset.extras_json_string.empty()) {
		nlohmann::json extras =
		        nlohmann::json::parse(model.asset.extras_json_string, nullptr, false);
		if (!extras.is_discarded() && extras.is_object() &&
		    extras.contains("talkinghead")) {
			if (Status s = readAvatarFacts(extras["talkinghead"], source, mesh); !s)
				return s.error();
			return mesh;
		}
	}
	if (Status s = readAvatarSidecar(path, mesh); !s)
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
	extras.emplace("talkinghead", toValue(avatarFactsJson(mesh)));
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
		model.accessors[static_cast<size_t>(acc)].minValues = { static_cast<double>(lo.x),
			                                                static_cast<double>(lo.y),
			                                                static_cast<double>(lo.z) };
		model.accessors[static_cast<size_t>(acc)].maxValues = { static_cast<double>(hi.x),
			                                                static_cast<double>(hi.y),
			                                                static_cast<double>(hi.z) };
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

} // namespace th
