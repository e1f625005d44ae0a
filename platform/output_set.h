#pragma once

// A command's outputs, committed together. Each output is written
// to a temporary sibling, and only when the whole command has succeeded are
// they renamed into place; a failure part-way (or an OutputSet destroyed
// without commit) removes every temporary and leaves each earlier output as it
// was. A folder output (a sequence of frames) is replaced whole, so no frame
// of an earlier run is left beside the new ones.
//
// The renames in commit() happen one after the other: a crash between two of
// them leaves some outputs new and some old, each of them whole.

#include <functional>
#include <string>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"

namespace th {

class OutputSet
{
public:
	OutputSet() = default;
	~OutputSet();
	OutputSet(const OutputSet &) = delete;
	OutputSet &operator=(const OutputSet &) = delete;

	// Where to write the file `target`: a temporary sibling of it. Refuses a
	// target that is something other than a regular file (checkOutputFile).
	Result<fs::path> stageFile(const fs::path &target);

	// A new, empty temporary folder to write the folder `target` into.
	// `target` must be absent, or a folder whose every entry is a file `ours`
	// accepts (what an earlier run wrote); anything else is refused, since
	// commit() replaces the folder whole.
	Result<fs::path> stageFolder(const fs::path &target,
	                             const std::function<bool(const std::string &name)> &ours);

	// Renames every staged output into place, in the order staged.
	Status commit();

	// `error` with each staged path in its message replaced by its target's:
	// a writer names the file it writes, the user knows only the target.
	Error explain(const Error &error) const;

private:
	struct Staged {
		fs::path target;
		fs::path temporary;
		bool folder;
	};
	std::vector<Staged> staged_;
	bool committed_ = false;
};

} // namespace th
