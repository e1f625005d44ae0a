// The avatar mesh's files (glb round trip, glTF with packed attributes, OBJ with a
// sidecar), their bad-input errors, and the binding to a model's reference frame.

#include <cstring>

#include <gtest/gtest.h>

#include "mesh_fixture.h"
#include "render/avatar_binding.h"
#include "render/avatar_generator.h"
#include "render/avatar_mesh.h"
#include "temp_dir.h"
#include "write_faults.h"

namespace th {
namespace {

using test::TempDir;
using test::writeText;

void expectSameMesh(const AvatarMesh &a, const AvatarMesh &b)
{
	ASSERT_EQ(a.numVertices(), b.numVertices());
	for (size_t v = 0; v < a.numVertices(); ++v) {
		EXPECT_EQ(a.positions[v], b.positions[v]) << v;
		if (!a.normals.empty()) {
			EXPECT_EQ(a.normals[v], b.normals[v]) << v;
		}
		if (!a.colours.empty()) {
			EXPECT_EQ(a.colours[v], b.colours[v]) << v;
		}
	}
	EXPECT_EQ(a.normals.size(), b.normals.size());
	EXPECT_EQ(a.colours.size(), b.colours.size());
	EXPECT_EQ(a.indices, b.indices);
	EXPECT_EQ(a.face, b.face);
	EXPECT_EQ(a.landmarkVertex, b.landmarkVertex);
	EXPECT_EQ(a.pointScheme, b.pointScheme);
}

// The error's message, or "" when there was none.
template <typename R>
std::string errorOf(const R &r)
{
	return r ? std::string() : r.error().message();
}

TEST(AvatarMesh, GlbRoundTrip)
{
	TempDir dir;
	const AvatarMesh mesh = test::tinyMesh();
	ASSERT_TRUE(mesh.validate("tiny"));
	ASSERT_TRUE(saveAvatarGlb(mesh, dir / "tiny.glb"));
	Result<AvatarMesh> back = loadAvatarMesh(dir / "tiny.glb");
	ASSERT_TRUE(back) << back.error().message();
	expectSameMesh(mesh, *back);
	// Nothing but the file itself is left behind (the write went through a rename).
	EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(AvatarMesh, GlbRoundTripWithoutOptionalArrays)
{
	TempDir dir;
	AvatarMesh mesh = test::tinyMesh();
	mesh.normals.clear();
	mesh.colours.clear();
	mesh.pointScheme.clear();
	ASSERT_TRUE(saveAvatarGlb(mesh, dir / "bare.glb"));
	Result<AvatarMesh> back = loadAvatarMesh(dir / "bare.glb");
	ASSERT_TRUE(back) << back.error().message();
	expectSameMesh(mesh, *back);
}

TEST(AvatarMesh, GeneratedAvatarRoundTrips)
{
	TempDir dir;
	cv::Size size;
	const ShapeVector mean = test::fixtureMeanShape(size);
	AvatarOptions options;
	options.faceVertices = 1000;
	Result<AvatarMesh> mesh = generateAvatar(mean, size, "ibug68", options);
	ASSERT_TRUE(mesh) << mesh.error().message();
	ASSERT_TRUE(saveAvatarGlb(*mesh, dir / "avatar.glb"));
	Result<AvatarMesh> back = loadAvatarMesh(dir / "avatar.glb");
	ASSERT_TRUE(back) << back.error().message();
	expectSameMesh(*mesh, *back);
}

TEST(AvatarMesh, SaveRefusesAnInvalidMesh)
{
	TempDir dir;
	AvatarMesh mesh = test::tinyMesh();
	mesh.landmarkVertex.push_back(99);
	const Status s = saveAvatarGlb(mesh, dir / "bad.glb");
	ASSERT_FALSE(s);
	EXPECT_NE(s.error().message().find("bad.glb"), std::string::npos);
	EXPECT_FALSE(fs::exists(dir / "bad.glb"));
}

std::string base64(const std::vector<uint8_t> &data)
{
	static const char *kAlphabet =
	        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
	std::string out;
	for (size_t i = 0; i < data.size(); i += 3) {
		uint32_t v = static_cast<uint32_t>(data[i]) << 16;
		if (i + 1 < data.size())
			v |= static_cast<uint32_t>(data[i + 1]) << 8;
		if (i + 2 < data.size())
			v |= data[i + 2];
		out += kAlphabet[(v >> 18) & 63];
		out += kAlphabet[(v >> 12) & 63];
		out += i + 1 < data.size() ? kAlphabet[(v >> 6) & 63] : '=';
		out += i + 2 < data.size() ? kAlphabet[v & 63] : '=';
	}
	return out;
}

template <typename T>
void append(std::vector<uint8_t> &buf, T v)
{
	uint8_t b[sizeof(T)];
	std::memcpy(b, &v, sizeof(T));
	buf.insert(buf.end(), b, b + sizeof(T));
}

// A hand-written .gltf in the forms other tools write: two primitives,
// interleaved positions with a byte stride, normalised ubyte RGB and ushort
// RGBA colours, ubyte and ushort indices, an embedded buffer, and the facts in
// a sidecar instead of the asset's extras.
TEST(AvatarMesh, ReadsGltfWithPackedAttributesAndSidecar)
{
	TempDir dir;
	std::vector<uint8_t> buf;
	// Primitive 0: 3 vertices, POSITION interleaved with 4 padding bytes (stride 16).
	const float p0[3][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 } };
	for (const auto &p : p0) {
		for (float c : p)
			append(buf, c);
		append(buf, uint32_t{ 0xdeadbeef });
	}
	const size_t pos1 = buf.size(); // 48
	const float p1[3][3] = { { 1, 1, 0 }, { 2, 1, 0 }, { 1, 2, 0.5f } };
	for (const auto &p : p1)
		for (float c : p)
			append(buf, c);
	const size_t col0 = buf.size(); // 84: ubyte RGB, padded to 4 per element
	for (uint8_t c : { 255, 0, 0, 0, 0, 255, 0, 0, 0, 0, 255, 0 })
		buf.push_back(c);
	const size_t col1 = buf.size(); // 96: ushort RGBA
	for (int v = 0; v < 3; ++v)
		for (uint16_t c :
		     { uint16_t{ 65535 }, uint16_t{ 0 }, uint16_t{ 32768 }, uint16_t{ 65535 } })
			append(buf, c);
	const size_t idx0 = buf.size();  // 120: ubyte indices
	for (uint8_t i : { 0, 1, 2, 0 }) // one byte of padding
		buf.push_back(i);
	const size_t idx1 = buf.size(); // 124: ushort indices
	for (uint16_t i : { 0, 2, 1, 0 })
		append(buf, i);
	const std::string gltf = R"({
  "asset": {"version": "2.0"},
  "buffers": [{"byteLength": )" + std::to_string(buf.size()) +
	                         R"(, "uri": "data:application/octet-stream;base64,)" +
	                         base64(buf) + R"("}],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": 48, "byteStride": 16},
    {"buffer": 0, "byteOffset": )" +
	                         std::to_string(pos1) +
	                         R"(, "byteLength": 36},
    {"buffer": 0, "byteOffset": )" +
	                         std::to_string(col0) +
	                         R"(, "byteLength": 12, "byteStride": 4},
    {"buffer": 0, "byteOffset": )" +
	                         std::to_string(col1) +
	                         R"(, "byteLength": 24},
    {"buffer": 0, "byteOffset": )" +
	                         std::to_string(idx0) +
	                         R"(, "byteLength": 3},
    {"buffer": 0, "byteOffset": )" +
	                         std::to_string(idx1) +
	                         R"(, "byteLength": 6}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
    {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3", "min": [1,1,0], "max": [2,2,0.5]},
    {"bufferView": 2, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC3"},
    {"bufferView": 3, "componentType": 5123, "normalized": true, "count": 3, "type": "VEC4"},
    {"bufferView": 4, "componentType": 5121, "count": 3, "type": "SCALAR"},
    {"bufferView": 5, "componentType": 5123, "count": 3, "type": "SCALAR"}],
  "meshes": [{"primitives": [
    {"attributes": {"POSITION": 0, "COLOR_0": 2}, "indices": 4},
    {"attributes": {"POSITION": 1, "COLOR_0": 3}, "indices": 5, "mode": 4}]}],
  "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0
})";
	writeText(dir / "packed.gltf", gltf);
	writeText(dir / "packed.avatar.json",
	          R"({"version": 1, "point_scheme": "p2", "face_vertices": [0, 1, 2, 5],
	              "landmark_vertices": [5, 0]})");
	Result<AvatarMesh> mesh = loadAvatarMesh(dir / "packed.gltf");
	ASSERT_TRUE(mesh) << mesh.error().message();
	ASSERT_EQ(mesh->numVertices(), 6u);
	EXPECT_EQ(mesh->positions[0], glm::vec3(0, 0, 0));
	EXPECT_EQ(mesh->positions[2], glm::vec3(0, 1, 0));
	EXPECT_EQ(mesh->positions[5], glm::vec3(1, 2, 0.5f));
	// The second primitive's indices count from its first vertex in the file.
	EXPECT_EQ(mesh->indices, (std::vector<uint32_t>{ 0, 1, 2, 3, 5, 4 }));
	ASSERT_EQ(mesh->colours.size(), 6u);
	EXPECT_EQ(mesh->colours[1], glm::vec4(0, 1, 0, 1)); // RGB gets alpha 1
	EXPECT_NEAR(mesh->colours[4].z, 32768.0f / 65535.0f, 1e-6);
	EXPECT_TRUE(mesh->normals.empty()); // none in the file: the renderer computes them
	EXPECT_EQ(mesh->face, (std::vector<uint8_t>{ 1, 1, 1, 0, 0, 1 }));
	EXPECT_EQ(mesh->landmarkVertex, (std::vector<int32_t>{ 5, 0 }));
	EXPECT_EQ(mesh->pointScheme, "p2");
}

const char *kObj = R"(# a quad, a triangle and a pentagon in the forms OBJ allows
mtllib none.mtl
o test
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 2 0 0.5
v 2 1 0.5
v 3 0.5 0.25
vt 0 0
vt 1 0
vt 1 1
vn 0 0 1
f 1 2 3 4
f 2/1 5/2 6/3
f -6/1/1 -3/2/1 -1/3/1 -2//1 3//1
s off
)";

TEST(AvatarMesh, ReadsObjWithSidecar)
{
	TempDir dir;
	writeText(dir / "head.obj", kObj);
	writeText(dir / "head.obj.avatar.json",
	          R"({"talkinghead": {"version": 1, "point_scheme": "ibug68",
	              "face_vertices": [0, 1, 2, 3], "landmark_vertices": [2, 3, 0]}})");
	Result<AvatarMesh> mesh = loadAvatarMesh(dir / "head.obj");
	ASSERT_TRUE(mesh) << mesh.error().message();
	ASSERT_EQ(mesh->numVertices(), 7u);
	EXPECT_EQ(mesh->positions[6], glm::vec3(3, 0.5f, 0.25f));
	// Quad and pentagon as fans about their first vertex; negative indices relative.
	EXPECT_EQ(mesh->indices,
	          (std::vector<uint32_t>{ 0, 1, 2, 0, 2, 3, 1, 4, 5, 1, 4, 6, 1, 6, 5, 1, 5, 2 }));
	EXPECT_EQ(mesh->face, (std::vector<uint8_t>{ 1, 1, 1, 1, 0, 0, 0 }));
	EXPECT_EQ(mesh->landmarkVertex, (std::vector<int32_t>{ 2, 3, 0 }));
	EXPECT_EQ(mesh->pointScheme, "ibug68");
	EXPECT_TRUE(mesh->colours.empty());
}

TEST(AvatarMesh, ReadsObjVertexColoursAndTheStemSidecar)
{
	TempDir dir;
	writeText(dir / "c.obj", "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n");
	writeText(dir / "c.avatar.json",
	          R"({"version": 1, "face_vertices": [0, 1, 2], "landmark_vertices": [1]})");
	Result<AvatarMesh> mesh = loadAvatarMesh(dir / "c.obj");
	ASSERT_TRUE(mesh) << mesh.error().message();
	ASSERT_EQ(mesh->colours.size(), 3u);
	EXPECT_EQ(mesh->colours[2], glm::vec4(0, 0, 1, 1));
	EXPECT_EQ(mesh->pointScheme, "");
}

// A sidecar with the given landmark list for the OBJ above.
std::string loadObjError(const std::string &faceVertices, const std::string &landmarks,
                         const std::string &obj = kObj)
{
	TempDir dir;
	writeText(dir / "bad.obj", obj);
	writeText(dir / "bad.obj.avatar.json", R"({"version": 1, "face_vertices": )" +
	                                               faceVertices + R"(, "landmark_vertices": )" +
	                                               landmarks + "}");
	const Result<AvatarMesh> mesh = loadAvatarMesh(dir / "bad.obj");
	const std::string message = errorOf(mesh);
	// Every error names the file it is about.
	if (!message.empty()) {
		EXPECT_NE(message.find("bad.obj"), std::string::npos) << message;
	}
	return message;
}

TEST(AvatarMesh, RejectsACorrespondenceNamingMissingVertices)
{
	const std::string m = loadObjError("[0, 1, 2, 3]", "[0, 99]");
	EXPECT_NE(m.find("landmark_vertices[1] names vertex 99 but the mesh has 7 vertices"),
	          std::string::npos)
	        << m;
	const std::string f = loadObjError("[0, -1]", "[0]");
	EXPECT_NE(f.find("face_vertices[1] names vertex -1"), std::string::npos) << f;
}

TEST(AvatarMesh, RejectsADuplicateConstrainedVertex)
{
	const std::string m = loadObjError("[0, 1, 2, 3]", "[2, 0, 2]");
	EXPECT_NE(m.find("landmarks 0 and 2 both constrain vertex 2"), std::string::npos) << m;
}

TEST(AvatarMesh, RejectsAConstrainedVertexOutsideTheFace)
{
	const std::string m = loadObjError("[0, 1, 2, 3]", "[1, 5]");
	EXPECT_NE(m.find("landmark 1 constrains vertex 5, which is not a face vertex"),
	          std::string::npos)
	        << m;
}

TEST(AvatarMesh, RejectsBadSidecars)
{
	EXPECT_NE(loadObjError("\"all\"", "[0]").find("no \"face_vertices\" array"),
	          std::string::npos);
	EXPECT_NE(loadObjError("[0]", "[]").find("the correspondence is empty"), std::string::npos);
	EXPECT_NE(loadObjError("[0, 1.5]", "[0]").find("face_vertices[1] is not an integer"),
	          std::string::npos);
	{
		TempDir dir;
		writeText(dir / "v.obj", kObj);
		writeText(dir / "v.obj.avatar.json",
		          R"({"version": 2, "face_vertices": [0], "landmark_vertices": [0]})");
		const Result<AvatarMesh> mesh = loadAvatarMesh(dir / "v.obj");
		ASSERT_FALSE(mesh);
		EXPECT_EQ(mesh.error().code(), ErrorCode::Unsupported);
		EXPECT_NE(mesh.error().message().find(
		                  "v.obj.avatar.json: talkinghead facts version 2"),
		          std::string::npos)
		        << mesh.error().message();
	}
	{
		TempDir dir;
		writeText(dir / "j.obj", kObj);
		writeText(dir / "j.obj.avatar.json", "{ \"version\": 1, ");
		const std::string m = errorOf(loadAvatarMesh(dir / "j.obj"));
		EXPECT_NE(m.find("j.obj.avatar.json: not valid JSON"), std::string::npos) << m;
	}
	{
		TempDir dir;
		writeText(dir / "none.obj", kObj);
		const Result<AvatarMesh> mesh = loadAvatarMesh(dir / "none.obj");
		ASSERT_FALSE(mesh);
		EXPECT_EQ(mesh.error().code(), ErrorCode::NotFound);
		EXPECT_NE(mesh.error().message().find("none.obj: no talkinghead facts"),
		          std::string::npos)
		        << mesh.error().message();
	}
}

TEST(AvatarMesh, RejectsBadObj)
{
	EXPECT_NE(loadObjError("[0]", "[0]", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
	                  .find("bad.obj:4: the face names vertex 4 of 3"),
	          std::string::npos);
	EXPECT_NE(loadObjError("[0]", "[0]", "v 0 0 zero\n").find("bad.obj:1: bad number"),
	          std::string::npos);
	EXPECT_NE(loadObjError("[0]", "[0]", "v 0 0 0\nv 1 0 0\nf 1 2\n")
	                  .find("a face needs at least 3 vertices"),
	          std::string::npos);
	EXPECT_NE(loadObjError("[0]", "[0]", "v 0 0 0\n").find("the mesh has no triangles"),
	          std::string::npos);
}

TEST(AvatarMesh, RejectsUnparsableGltf)
{
	TempDir dir;
	writeText(dir / "broken.gltf", "{ \"asset\": { \"version\": \"2.0\" ");
	std::string m = errorOf(loadAvatarMesh(dir / "broken.gltf"));
	EXPECT_NE(m.find("broken.gltf: not a valid glTF file"), std::string::npos) << m;

	writeText(dir / "broken.glb", std::string("glTF\x02\0\0\0garbage", 15));
	m = errorOf(loadAvatarMesh(dir / "broken.glb"));
	EXPECT_NE(m.find("broken.glb: not a valid glTF file"), std::string::npos) << m;

	// A valid glb cut short.
	ASSERT_TRUE(saveAvatarGlb(test::tinyMesh(), dir / "whole.glb"));
	std::string bytes = test::readText(dir / "whole.glb");
	writeText(dir / "cut.glb", bytes.substr(0, bytes.size() / 2));
	m = errorOf(loadAvatarMesh(dir / "cut.glb"));
	EXPECT_NE(m.find("cut.glb"), std::string::npos) << m;

	m = errorOf(loadAvatarMesh(dir / "absent.glb"));
	EXPECT_NE(m.find("absent.glb"), std::string::npos) << m;
	m = errorOf(loadAvatarMesh(dir / "mesh.stl"));
	EXPECT_NE(m.find("mesh.stl: not an avatar mesh file"), std::string::npos) << m;
}

TEST(AvatarMesh, RejectsAnAccessorPastItsBuffer)
{
	TempDir dir;
	writeText(dir / "short.gltf", R"({
  "asset": {"version": "2.0"},
  "buffers": [{"byteLength": 12, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAA"}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 12}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}]
})");
	const std::string m = errorOf(loadAvatarMesh(dir / "short.gltf"));
	EXPECT_NE(m.find("short.gltf"), std::string::npos) << m;
	EXPECT_FALSE(m.empty());
}

TEST(AvatarMesh, RejectsCountsThatWouldWrapTheBoundsCheck)
{
	// 36 bytes of positions (3 VEC3) and 12 of u32 indices. A count of 2^62 + 1
	// makes stride x (count - 1) a multiple of 2^64: an unchecked product wraps
	// to an end offset inside the buffer and the reader walks off its end.
	const std::string head = R"({
  "asset": {"version": "2.0"},
  "buffers": [{"byteLength": 48, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAEAAAACAAAA"}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                  {"buffer": 0, "byteOffset": 36, "byteLength": 12}],
  "accessors": [)";
	const std::string tail = R"(],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}]
})";
	const std::string positions =
	        R"({"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"})";
	const std::string indices =
	        R"({"bufferView": 1, "componentType": 5125, "count": 3, "type": "SCALAR"})";
	const std::string huge = "4611686018427387905";
	const std::vector<std::pair<std::string, std::string>> cases = {
		{ "positions", R"({"bufferView": 0, "componentType": 5126, "count": )" + huge +
		                       R"(, "type": "VEC3"},)" + indices },
		{ "indices", positions + R"(, {"bufferView": 1, "componentType": 5125, "count": )" +
		                     huge + R"(, "type": "SCALAR"})" },
		{ "offset", positions +
		                    R"(, {"bufferView": 1, "byteOffset": 18446744073709551612, )"
		                    R"("componentType": 5125, "count": 1, "type": "SCALAR"})" },
	};
	TempDir dir;
	for (const auto &[name, accessors] : cases) {
		const fs::path file = dir / (name + ".gltf");
		writeText(file, head + accessors + tail);
		const std::string m = errorOf(loadAvatarMesh(file));
		EXPECT_NE(m.find(file.string()), std::string::npos) << name << ": " << m;
		EXPECT_NE(m.find("past the end"), std::string::npos) << name << ": " << m;
	}
	// The honest file reads, so the faults above are the counts and nothing else.
	writeText(dir / "honest.gltf", head + positions + "," + indices + tail);
	writeText(dir / "honest.gltf.avatar.json",
	          R"({"version": 1, "face_vertices": [0, 1, 2], "landmark_vertices": [0]})");
	const Result<AvatarMesh> ok = loadAvatarMesh(dir / "honest.gltf");
	ASSERT_TRUE(ok) << ok.error().message();
	EXPECT_EQ(ok->positions.size(), 3u);
}

TEST(AvatarMesh, RejectsNestingThatWouldOverflowTheStack)
{
	const std::string deep = std::string(100000, '[') + std::string(100000, ']');
	TempDir dir;
	// In the glTF's own JSON (its extras), in a .glb's JSON chunk, and in a sidecar.
	ASSERT_TRUE(saveAvatarGlb(test::tinyMesh(), dir / "whole.glb"));
	std::string glb = test::readText(dir / "whole.glb");
	uint32_t jsonLength = 0;
	std::memcpy(&jsonLength, glb.data() + 12, 4);
	std::string json = glb.substr(20, jsonLength);
	const size_t brace = json.rfind('}');
	ASSERT_NE(brace, std::string::npos);
	writeText(dir / "deep.gltf",
	          "{\"asset\": {\"version\": \"2.0\", \"extras\": " + deep + "}}");
	std::string m = errorOf(loadAvatarMesh(dir / "deep.gltf"));
	EXPECT_NE(m.find("deep.gltf: JSON nested deeper than 64 levels"), std::string::npos) << m;

	std::string deepJson = json.substr(0, brace) + ", \"extras\": " + deep + "}";
	while (deepJson.size() % 4)
		deepJson += ' ';
	std::string deepGlb = glb.substr(0, 12);
	const uint32_t newLength = static_cast<uint32_t>(deepJson.size());
	deepGlb.append(reinterpret_cast<const char *>(&newLength), 4);
	deepGlb += glb.substr(16, 4) + deepJson + glb.substr(20 + jsonLength);
	const uint32_t total = static_cast<uint32_t>(deepGlb.size());
	std::memcpy(deepGlb.data() + 8, &total, 4);
	writeText(dir / "deep.glb", deepGlb);
	m = errorOf(loadAvatarMesh(dir / "deep.glb"));
	EXPECT_NE(m.find("deep.glb: JSON nested deeper than 64 levels"), std::string::npos) << m;

	writeText(dir / "s.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
	writeText(dir / "s.obj.avatar.json", "{\"version\": 1, \"x\": " + deep + "}");
	m = errorOf(loadAvatarMesh(dir / "s.obj"));
	EXPECT_NE(m.find("s.obj.avatar.json: JSON nested deeper than 64 levels"), std::string::npos)
	        << m;
}

TEST(AvatarMesh, ValidateNamesTheFault)
{
	const auto fault = [](AvatarMesh m) {
		const Status s = m.validate("src.glb");
		return s ? std::string() : s.error().message();
	};
	EXPECT_EQ(fault(test::tinyMesh()), "");
	AvatarMesh m = test::tinyMesh();
	m.face.pop_back();
	EXPECT_EQ(fault(m), "src.glb: the face array has 11 entries for 12 vertices");
	m = test::tinyMesh();
	m.colours.pop_back();
	EXPECT_EQ(fault(m), "src.glb: the colours array has 11 entries for 12 vertices");
	m = test::tinyMesh();
	m.normals.push_back({});
	EXPECT_EQ(fault(m), "src.glb: the normals array has 13 entries for 12 vertices");
	m = test::tinyMesh();
	m.indices.pop_back();
	EXPECT_EQ(fault(m), "src.glb: 35 triangle indices is not a multiple of 3");
	m = test::tinyMesh();
	m.indices[7] = 12;
	EXPECT_EQ(fault(m), "src.glb: triangle 2 names vertex 12 but the mesh has 12 vertices");
	m = test::tinyMesh();
	m.landmarkVertex[1] = -3;
	EXPECT_EQ(fault(m), "src.glb: landmark 1 names vertex -3 but the mesh has 12 vertices");
	m = test::tinyMesh();
	m.positions[4].y = std::numeric_limits<float>::quiet_NaN();
	EXPECT_EQ(fault(m), "src.glb: vertex 4 has a non-finite position");
}

TEST(AvatarMesh, NormalsOfAFlatMeshPointUp)
{
	AvatarMesh m = test::tinyMesh();
	for (glm::vec3 &p : m.positions)
		p.z = 0;
	for (const glm::vec3 &n : computeVertexNormals(m))
		EXPECT_NEAR(glm::distance(n, glm::vec3(0, 0, 1)), 0.0f, 1e-6f);
}

// --- The binding ---

TEST(AvatarBinding, RejectsALandmarkCountMismatch)
{
	cv::Size size;
	const ShapeVector mean = test::fixtureMeanShape(size);
	const Result<AvatarBinding> b =
	        AvatarBinding::create(test::tinyMesh(), mean, size, "tiny.glb");
	ASSERT_FALSE(b);
	EXPECT_EQ(b.error().message(),
	          "the avatar tiny.glb has 3 landmark vertices but the model has 68 points");
}

TEST(AvatarBinding, MapsTheReferenceFrameOntoTheMesh)
{
	// The tiny mesh's landmarks (0.1, 0), (0, 0.1), (0.1, 0.1) against a reference
	// frame at 200 px per mesh unit with y down: scale 1/200, exact fit.
	const AvatarMesh mesh = test::tinyMesh();
	ShapeVector mean(6);
	mean << 30, 50, 10, 30, 30, 30; // (10 + 200 x, 50 - 200 y)
	const cv::Size size(64, 60);
	Result<AvatarBinding> b = AvatarBinding::create(mesh, mean, size, "tiny");
	ASSERT_TRUE(b) << b.error().message();
	EXPECT_NEAR(b->meshUnitsPerPixel(), 1.0 / 200, 1e-9);
	EXPECT_NEAR(b->fitResidual(), 0.0, 1e-7);
	// Vertex 0 at mesh (0, 0) is reference pixel (10, 50); vertex 11 at (0.3, 0.2)
	// is (70, 10).
	ASSERT_EQ(b->texCoords().size(), mesh.numVertices());
	EXPECT_NEAR(b->texCoords()[0].x, 10.5f / 64, 1e-6);
	EXPECT_NEAR(b->texCoords()[0].y, 50.5f / 60, 1e-6);
	EXPECT_NEAR(b->texCoords()[11].x, 70.5f / 64, 1e-6);
	EXPECT_NEAR(b->texCoords()[11].y, 10.5f / 60, 1e-6);
	const glm::dvec2 r = b->toReference(b->toMesh({ 12.5, 40.25 }));
	EXPECT_NEAR(r.x, 12.5, 1e-9);
	EXPECT_NEAR(r.y, 40.25, 1e-9);

	// Eq. (4): a landmark moved 20 px right and 10 px down moves its vertex by
	// (0.1, -0.05) mesh units; the others stay.
	ShapeVector shape = mean;
	shape[2] += 20;
	shape[3] += 10;
	float u[9];
	b->displacements(shape, u);
	const float expect[9] = { 0, 0, 0, 0.1f, -0.05f, 0, 0, 0, 0 };
	for (int k = 0; k < 9; ++k)
		EXPECT_NEAR(u[k], expect[k], 1e-7) << k;
}

TEST(AvatarBinding, FitsARotatedReferenceByLeastSquares)
{
	// The mean shape rotated by 30 degrees and scaled: the binding undoes both.
	const AvatarMesh mesh = test::tinyMesh();
	const double c = std::cos(0.5236), s = std::sin(0.5236);
	ShapeVector mean(6);
	for (int i = 0; i < 3; ++i) {
		const glm::vec3 p = mesh.positions[static_cast<size_t>(
		        mesh.landmarkVertex[static_cast<size_t>(i)])];
		const double x = 300 * p.x, y = -300 * p.y; // y down
		mean[2 * i] = 40 + c * x - s * y;
		mean[2 * i + 1] = 80 + s * x + c * y;
	}
	Result<AvatarBinding> b = AvatarBinding::create(mesh, mean, cv::Size(128, 128), "tiny");
	ASSERT_TRUE(b) << b.error().message();
	EXPECT_NEAR(b->meshUnitsPerPixel(), 1.0 / 300, 1e-9);
	EXPECT_NEAR(b->fitResidual(), 0.0, 1e-7);
	for (int i = 0; i < 3; ++i) {
		const glm::vec3 p = mesh.positions[static_cast<size_t>(
		        mesh.landmarkVertex[static_cast<size_t>(i)])];
		const glm::dvec2 m = b->toMesh({ mean[2 * i], mean[2 * i + 1] });
		EXPECT_NEAR(m.x, p.x, 1e-7);
		EXPECT_NEAR(m.y, p.y, 1e-7);
	}
}

TEST(AvatarMesh, SaveSurvivesWriteFaults)
{
	const AvatarMesh mesh = test::tinyMesh();
	test::TempDir dir;
	test::checkWriteFaults(dir / "avatar.glb",
	                       [&](const fs::path &p) { return saveAvatarGlb(mesh, p); });
}

} // namespace
} // namespace th
