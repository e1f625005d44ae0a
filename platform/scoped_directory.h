#pragma once

// A scratch folder that goes, with everything in it, when its owner does: the
// work folders of tools that leave files behind (sphinxtrain's) and of
// evaluations that make models of their own.

#include <filesystem>

namespace th {

namespace fs = std::filesystem;

class ScopedDirectory
{
public:
	ScopedDirectory() = default;
	// Takes `dir` (which may not exist yet) to remove at the end.
	explicit ScopedDirectory(fs::path dir) : dir_(std::move(dir)) {}
	~ScopedDirectory();
	ScopedDirectory(const ScopedDirectory &) = delete;
	ScopedDirectory &operator=(const ScopedDirectory &) = delete;

	const fs::path &path() const { return dir_; }
	// The folder to remove at the end instead (the one held before stays).
	void reset(fs::path dir) { dir_ = std::move(dir); }
	// Keeps the folder: for an error that names a file in it.
	void release() { dir_.clear(); }

private:
	fs::path dir_;
};

} // namespace th
