// A command's outputs, committed together only when it succeeds.

#include <string>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "platform/output_set.h"
#include "temp_dir.h"

namespace th {
namespace {

bool isFrame(const std::string &name)
{
	return name.rfind("frame_", 0) == 0;
}

size_t entries(const fs::path &dir)
{
	size_t n = 0;
	for ([[maybe_unused]] const auto &e : fs::directory_iterator(dir))
		n++;
	return n;
}

TEST(OutputSet, NothingIsReplacedUntilCommit)
{
	test::TempDir dir;
	test::writeText(dir / "a.csv", "earlier a");
	{
		OutputSet outputs;
		Result<fs::path> a = outputs.stageFile(dir / "a.csv");
		Result<fs::path> b = outputs.stageFile(dir / "b.csv");
		ASSERT_TRUE(a && b);
		ASSERT_TRUE(writeFileAtomic(*a, "new a"));
		ASSERT_TRUE(writeFileAtomic(*b, "new b"));
		EXPECT_EQ(test::readText(dir / "a.csv"), "earlier a");
		EXPECT_FALSE(fs::exists(dir / "b.csv"));
		// Destroyed without commit: the command failed.
	}
	EXPECT_EQ(test::readText(dir / "a.csv"), "earlier a");
	EXPECT_FALSE(fs::exists(dir / "b.csv"));
	EXPECT_EQ(entries(dir.path()), 1u) << "a staged file was left behind";

	OutputSet outputs;
	Result<fs::path> a = outputs.stageFile(dir / "a.csv");
	Result<fs::path> b = outputs.stageFile(dir / "b.csv");
	ASSERT_TRUE(a && b);
	ASSERT_TRUE(writeFileAtomic(*a, "new a"));
	ASSERT_TRUE(writeFileAtomic(*b, "new b"));
	ASSERT_TRUE(outputs.commit());
	EXPECT_EQ(test::readText(dir / "a.csv"), "new a");
	EXPECT_EQ(test::readText(dir / "b.csv"), "new b");
	EXPECT_EQ(entries(dir.path()), 2u);
}

TEST(OutputSet, AFolderIsReplacedWhole)
{
	test::TempDir dir;
	const fs::path frames = dir / "frames";
	fs::create_directories(frames);
	for (const char *name : { "frame_00000.png", "frame_00001.png", "frame_00002.png" })
		test::writeText(frames / name, "old");
	OutputSet outputs;
	Result<fs::path> staged = outputs.stageFolder(frames, isFrame);
	ASSERT_TRUE(staged) << staged.error().message();
	test::writeText(*staged / "frame_00000.png", "new");
	EXPECT_EQ(entries(frames), 3u);
	ASSERT_TRUE(outputs.commit());
	EXPECT_EQ(entries(frames), 1u) << "frames of the earlier run were left";
	EXPECT_EQ(test::readText(frames / "frame_00000.png"), "new");
	EXPECT_EQ(entries(dir.path()), 1u) << "the earlier folder was left aside";
}

TEST(OutputSet, RefusesWhatItWouldDestroy)
{
	test::TempDir dir;
	const fs::path frames = dir / "frames";
	fs::create_directories(frames);
	test::writeText(frames / "frame_00000.png", "old");
	test::writeText(frames / "notes.txt", "the user's");
	OutputSet outputs;
	Result<fs::path> r = outputs.stageFolder(frames, isFrame);
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("notes.txt"), std::string::npos) << r.error().message();
	test::writeText(dir / "file", "x");
	EXPECT_FALSE(outputs.stageFolder(dir / "file", isFrame));
	ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
	r = outputs.stageFile(dir / "fifo");
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("a FIFO"), std::string::npos) << r.error().message();
	EXPECT_FALSE(outputs.stageFile(frames));
	ASSERT_TRUE(outputs.commit());
	EXPECT_EQ(test::readText(frames / "notes.txt"), "the user's");
}

TEST(OutputSet, ErrorsNameTheTargetNotTheStagedFile)
{
	test::TempDir dir;
	OutputSet outputs;
	Result<fs::path> staged = outputs.stageFile(dir / "out.mp4");
	ASSERT_TRUE(staged);
	const Error e{ ErrorCode::Io,
		       staged->string() + ": write failed: No space left on device" };
	EXPECT_EQ(outputs.explain(e).message(),
	          (dir / "out.mp4").string() + ": write failed: No space left on device");
	EXPECT_EQ(outputs.explain(e).code(), ErrorCode::Io);
}

TEST(OutputSet, AStagedFileNeverWrittenIsNotCommitted)
{
	test::TempDir dir;
	test::writeText(dir / "a.csv", "earlier");
	OutputSet outputs;
	ASSERT_TRUE(outputs.stageFile(dir / "a.csv"));
	ASSERT_TRUE(outputs.commit());
	EXPECT_EQ(test::readText(dir / "a.csv"), "earlier");
}

} // namespace
} // namespace th
