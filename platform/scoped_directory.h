#pragma once

// A scratch folder that goes, with everything in it, when its owner does: the
// work folders of tools that leave files behind (sphinxtrain's) and of
// evaluations that make models of their own.

#include <filesystem>
#include <utility>

namespace th {

namespace fs = std::filesystem;

class ScopedDirectory
{
public:
	ScopedDirectory() = default;
	// Takes `dir` (which may not exist yet) to remove at the end.
	explicit ScopedDirectory(fs::path dir) : dir_(std::move(dir)) {}
	~ScopedDirectory();
	// One owner: a copy or a move would remove the folder twice or early.
	ScopedDirectory(const ScopedDirectory &) = delete;
	ScopedDirectory &operator=(const ScopedDirectory &) = delete;
	ScopedDirectory(ScopedDirectory &&) = delete;
	ScopedDirectory &operator=(ScopedDirectory &&) = delete;

	const fs::path &path() const { return dir_; }
	// Removes the folder held (if any) now, and takes `dir` to remove at the end.
	void reset(fs::path dir);
	// Keeps the folder: for an error that names a file in it.
	void release() { dir_.clear(); }

private:
	fs::path dir_;
};

} // namespace th
