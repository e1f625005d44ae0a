#include "write_faults.h"

#include <cerrno>
#include <cstring>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "limited_child.h"
#include "temp_dir.h"

namespace th::test {

namespace fs = std::filesystem;

namespace {

uint64_t sizeOf(const fs::path &path)
{
	if (!fs::is_directory(path))
		return fs::file_size(path);
	// A folder's writes fail at its largest file.
	uint64_t largest = 0;
	for (const auto &e : fs::recursive_directory_iterator(path))
		if (e.is_regular_file())
			largest = std::max<uint64_t>(largest, e.file_size());
	return largest;
}

} // namespace

std::map<std::string, std::string> snapshotFolder(const fs::path &dir)
{
	std::map<std::string, std::string> entries;
	for (const auto &e : fs::recursive_directory_iterator(dir)) {
		const std::string name = fs::relative(e.path(), dir).string();
		entries[name] = e.is_regular_file() ? readText(e.path()) : std::string();
	}
	return entries;
}

void checkWriteFaults(const fs::path &target, const std::function<Status(const fs::path &)> &write,
                      OutputKind kind)
{
	const fs::path dir = target.parent_path();
	fs::create_directories(dir);

	// The size of the output, from a write beside the target.
	const fs::path probe = dir / ("probe-" + target.filename().string());
	if (Status s = write(probe); !s) {
		ADD_FAILURE() << "the unlimited write failed: " << s.error().message();
		return;
	}
	const uint64_t size = sizeOf(probe);
	fs::remove_all(probe);
	ASSERT_GT(size, 1u) << "the writer wrote nothing";

	// The earlier contents the faulty writes must leave alone.
	fs::remove_all(target);
	if (kind == OutputKind::Folder) {
		fs::create_directories(target);
		writeText(target / "earlier.txt", "earlier contents\n");
	} else {
		writeText(target, "earlier contents\n");
	}
	const auto before = snapshotFolder(dir);
	const std::string fault = std::strerror(EFBIG);

	for (uint64_t limit : { uint64_t{ 0 }, size / 2, size - 1 }) {
		SCOPED_TRACE("writes limited to " + std::to_string(limit) + " of " +
		             std::to_string(size) + " bytes");
		const ChildOutcome out =
		        runLimited(fileSizeLimit(limit), [&] { return write(target); });
		EXPECT_TRUE(out.failedCleanly()) << out.describe();
		EXPECT_NE(out.message.find(target.string()), std::string::npos)
		        << "the message does not name " << target << ": " << out.message;
		EXPECT_NE(out.message.find(fault), std::string::npos)
		        << "the message does not name the fault (" << fault << "): " << out.message;
		EXPECT_EQ(snapshotFolder(dir), before)
		        << "the earlier output was changed, or something was left beside it";
	}

	// With room for the whole output the same write succeeds.
	const ChildOutcome out =
	        runLimited(fileSizeLimit(size + 65536), [&] { return write(target); });
	EXPECT_TRUE(out.ok()) << out.describe();
	EXPECT_NE(snapshotFolder(dir), before) << "the successful write changed nothing";
}

} // namespace th::test
