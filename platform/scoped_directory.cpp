#include "platform/scoped_directory.h"

#include <system_error>

namespace th {

ScopedDirectory::~ScopedDirectory()
{
	if (dir_.empty())
		return;
	// Nothing to report to from a destructor; what cannot be removed stays.
	std::error_code ignored;
	fs::remove_all(dir_, ignored);
}

} // namespace th
