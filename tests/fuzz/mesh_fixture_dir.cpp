#include "mesh_fixture_dir.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include <unistd.h>

#include "fuzz_input.h"

namespace th::fuzz {

MeshFixtureDir::MeshFixtureDir(
        const std::string &name,
        std::initializer_list<std::pair<const char *, const char *>> companions)
{
	std::string pattern =
	        (std::filesystem::temp_directory_path() / "th-fuzz-mesh-XXXXXX").string();
	if (!::mkdtemp(pattern.data())) {
		std::perror("mkdtemp");
		std::abort();
	}
	dir_ = pattern;
	mesh_ = dir_ / name;
	// The input file's /proc/self/fd path names this process's memfd.
	std::filesystem::create_symlink(inputFile().write(nullptr, 0), mesh_);
	for (const auto &[file, content] : companions)
		std::ofstream(dir_ / file, std::ios::binary) << content;
}

MeshFixtureDir::~MeshFixtureDir()
{
	std::error_code ec;
	std::filesystem::remove_all(dir_, ec);
}

} // namespace th::fuzz
