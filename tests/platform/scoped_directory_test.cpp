#include <fstream>

#include <gtest/gtest.h>

#include "platform/scoped_directory.h"
#include "temp_dir.h"

namespace th {
namespace {

TEST(ScopedDirectory, RemovesItsFolderAndWhatIsInItAtTheEnd)
{
	test::TempDir dir;
	const fs::path work = dir.path() / "work";
	{
		const ScopedDirectory scratch(work);
		EXPECT_EQ(scratch.path(), work);
		fs::create_directories(work / "deep" / "er");
		std::ofstream(work / "deep" / "er" / "log.txt") << "kept until the end\n";
		EXPECT_TRUE(fs::exists(work / "deep" / "er" / "log.txt"));
	}
	EXPECT_FALSE(fs::exists(work));
	EXPECT_TRUE(fs::exists(dir.path()));
}

TEST(ScopedDirectory, KeepsAReleasedFolderAndToleratesAMissingOne)
{
	test::TempDir dir;
	const fs::path kept = dir.path() / "kept";
	{
		ScopedDirectory scratch;
		EXPECT_TRUE(scratch.path().empty());
		scratch.reset(kept);
		fs::create_directories(kept);
		std::ofstream(kept / "bw.log") << "the error names this file\n";
		scratch.release();
		EXPECT_TRUE(scratch.path().empty());
	}
	EXPECT_TRUE(fs::exists(kept / "bw.log"));
	// Never made: nothing to remove, and no complaint.
	EXPECT_NO_THROW({ const ScopedDirectory never(dir.path() / "never"); });
	EXPECT_TRUE(fs::exists(kept));
}

TEST(ScopedDirectory, ResetRemovesTheFolderItHeld)
{
	test::TempDir dir;
	const fs::path first = dir.path() / "first", second = dir.path() / "second";
	fs::create_directories(first / "sub");
	fs::create_directories(second);
	{
		ScopedDirectory scratch(first);
		scratch.reset(second);
		EXPECT_FALSE(fs::exists(first));
		EXPECT_TRUE(fs::exists(second));
		EXPECT_EQ(scratch.path(), second);
	}
	EXPECT_FALSE(fs::exists(second));
}

} // namespace
} // namespace th
