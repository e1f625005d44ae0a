#include "render/avatar_sidecar.h"

#include "platform/file.h"
#include "platform/json_limits.h"

namespace th {

namespace {

constexpr uint64_t kMaxSidecarBytes = uint64_t{ 64 } << 20;
constexpr int kFactsVersion = 1;

} // namespace

Error meshFault(const std::string &source, const std::string &what)
{
	return { ErrorCode::Corrupt, source + ": " + what };
}

nlohmann::json avatarFactsJson(const AvatarMesh &mesh)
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

Status readAvatarFacts(const nlohmann::json &facts, const std::string &source, AvatarMesh &mesh)
{
	try {
		if (!facts.is_object())
			return meshFault(source, "the talkinghead facts are not a JSON object");
		if (!facts.contains("version") || !facts["version"].is_number_integer())
			return meshFault(source, "the talkinghead facts have no version");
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
				return meshFault(source,
				                 std::string("the talkinghead facts have no \"") +
				                         key + "\" array");
			const nlohmann::json &a = facts[key];
			if (a.size() > n)
				return meshFault(source, std::string(key) + " has " +
				                                 std::to_string(a.size()) +
				                                 " entries for " +
				                                 std::to_string(n) + " vertices");
			out.reserve(a.size());
			for (size_t i = 0; i < a.size(); ++i) {
				if (!a[i].is_number_integer())
					return meshFault(source, std::string(key) + "[" +
					                                 std::to_string(i) +
					                                 "] is not an integer");
				const int64_t v = a[i].get<int64_t>();
				if (v < 0 || static_cast<uint64_t>(v) >= n)
					return meshFault(
					        source, std::string(key) + "[" + std::to_string(i) +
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
		return meshFault(source, std::string("bad talkinghead facts: ") + e.what());
	}
	return Status::success();
}

Status readAvatarSidecar(const fs::path &meshPath, AvatarMesh &mesh)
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
		return meshFault(sidecar.string(), "not valid JSON");
	if (j.is_object() && j.contains("talkinghead"))
		j = j["talkinghead"];
	return readAvatarFacts(j, sidecar.string(), mesh);
}

} // namespace th
