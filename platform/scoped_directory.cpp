#include "platform/scoped_directory.h"

#include <system_error>
#include <utility>

namespace th {

namespace {

void removeQuietly(const fs::path &dir)
{
	if (dir.empty())
		return;
	// Nothing to report to from a destructor; what cannot be removed stays.
	std::error_code ignored;
	fs::remove_all(dir, ignored);
}

} // namespace

ScopedDirectory::~ScopedDirectory()
{
	removeQuietly(dir_);
}

void ScopedDirectory::reset(fs::path dir)
{
	removeQuietly(dir_);
	dir_ = std::move(dir);
}

} // namespace th
