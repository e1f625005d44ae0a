#pragma once

// The mesh fuzz targets' input under a mesh file name: a folder of this
// process's where `name` is a symbolic link to the in-memory input file, with
// fixed companion files beside it (a sidecar, say), so that a reader that finds
// files by the mesh's name runs all the way.

#include <filesystem>
#include <string>

namespace th::fuzz {

// Talkinghead facts for a mesh of at least three vertices: the first three are
// face, landmarks constrain vertices 0 and 2.
inline constexpr const char kTriangleFacts[] =
        R"({"talkinghead": {"version": 1, "point_scheme": "", "face_vertices": [0, 1, 2],)"
        R"( "landmark_vertices": [0, 2]}})";

class MeshFixtureDir
{
public:
	// `name` ("mesh.obj"), and each companion file name with its content.
	MeshFixtureDir(const std::string &name,
	               std::initializer_list<std::pair<const char *, const char *>> companions);
	~MeshFixtureDir();
	MeshFixtureDir(const MeshFixtureDir &) = delete;
	MeshFixtureDir &operator=(const MeshFixtureDir &) = delete;

	// The input's path, which reads as the current input file.
	const std::filesystem::path &meshPath() const { return mesh_; }

private:
	std::filesystem::path dir_;
	std::filesystem::path mesh_;
};

} // namespace th::fuzz
