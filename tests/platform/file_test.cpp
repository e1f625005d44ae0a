#include <array>
#include <fstream>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "platform/file.h"
#include "platform/json_limits.h"
#include "temp_dir.h"

namespace th {
namespace {

using test::TempDir;

void writeText(const fs::path &path, const std::string &text)
{
	std::ofstream(path) << text;
}

std::string readText(const fs::path &path)
{
	Result<std::string> r = readFile(path);
	return r ? *r : "<" + r.error().message() + ">";
}

TEST(File, ReadingAFifoFailsInsteadOfBlocking)
{
	TempDir dir;
	const fs::path fifo = dir / "model.fifo";
	ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
	// No writer ever opens it: a blocking open would hang the test here.
	Result<std::string> r = readFile(fifo);
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("a FIFO"), std::string::npos) << r.error().message();
	EXPECT_NE(r.error().message().find(fifo.string()), std::string::npos);
	Status in = checkInputFile(fifo);
	ASSERT_FALSE(in);
	EXPECT_NE(in.error().message().find("a FIFO"), std::string::npos);
}

TEST(File, InputsMustBeRegularFiles)
{
	TempDir dir;
	writeText(dir / "a.txt", "x");
	EXPECT_TRUE(checkInputFile(dir / "a.txt"));
	fs::create_symlink(dir / "a.txt", dir / "link.txt");
	EXPECT_TRUE(checkInputFile(dir / "link.txt")); // a link to a file is that file
	Status folder = checkInputFile(dir.path());
	ASSERT_FALSE(folder);
	EXPECT_NE(folder.error().message().find("a folder"), std::string::npos);
	Status missing = checkInputFile(dir / "none.txt");
	ASSERT_FALSE(missing);
	EXPECT_EQ(missing.error().code(), ErrorCode::NotFound);
	Status device = checkInputFile("/dev/null");
	ASSERT_FALSE(device);
	EXPECT_NE(device.error().message().find("a device"), std::string::npos);
}

TEST(File, AnOutputNeverReplacesWhatIsNotARegularFile)
{
	TempDir dir;
	// A FIFO, a symbolic link and a folder at the output path all survive the write.
	const fs::path fifo = dir / "out.fifo";
	ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
	writeText(dir / "target.txt", "keep");
	const fs::path link = dir / "out.link";
	fs::create_symlink(dir / "target.txt", link);
	const fs::path folder = dir / "out.dir";
	fs::create_directory(folder);

	for (const fs::path &p : { fifo, link, folder }) {
		Status s = writeFileAtomic(p, "new");
		ASSERT_FALSE(s) << p;
		EXPECT_NE(s.error().message().find(p.string()), std::string::npos);
		EXPECT_NE(s.error().message().find("only ever replaces a regular file"),
		          std::string::npos)
		        << s.error().message();
	}
	struct stat st {
	};
	ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
	EXPECT_TRUE(S_ISFIFO(st.st_mode));
	ASSERT_EQ(::lstat(link.c_str(), &st), 0);
	EXPECT_TRUE(S_ISLNK(st.st_mode));
	EXPECT_EQ(readText(dir / "target.txt"), "keep");
	EXPECT_TRUE(fs::is_directory(folder));
	// No temporary file is left behind by the refused writes.
	int entries = 0;
	for (const auto &e : fs::directory_iterator(dir.path())) {
		(void)e;
		entries++;
	}
	EXPECT_EQ(entries, 4);

	// A regular file is replaced, and a new one created.
	writeText(dir / "plain.txt", "old");
	ASSERT_TRUE(writeFileAtomic(dir / "plain.txt", "new"));
	EXPECT_EQ(readText(dir / "plain.txt"), "new");
	ASSERT_TRUE(writeFileAtomic(dir / "fresh.txt", "made"));
	EXPECT_EQ(readText(dir / "fresh.txt"), "made");
}

TEST(File, AnOutputMustNotBeAnInput)
{
	TempDir dir;
	writeText(dir / "model.bin", "m");
	writeText(dir / "video.avi", "v");
	fs::create_symlink(dir / "model.bin", dir / "alias.bin");
	const std::array<fs::path, 2> inputs{ dir / "model.bin", dir / "video.avi" };

	EXPECT_TRUE(checkOutputNotInput(dir / "codebook.bin", inputs));
	Status same = checkOutputNotInput(dir / "model.bin", inputs);
	ASSERT_FALSE(same);
	EXPECT_NE(same.error().message().find("is also an input"), std::string::npos);
	// The same file under another name, and the same path spelt differently.
	EXPECT_FALSE(checkOutputNotInput(dir / "alias.bin", inputs));
	EXPECT_FALSE(checkOutputNotInput(dir.path() / "sub" / ".." / "video.avi", inputs));
	// An input that does not exist yet still cannot be the output.
	const std::array<fs::path, 1> planned{ dir / "later.csv" };
	EXPECT_FALSE(checkOutputNotInput(dir / "later.csv", planned));
}

TEST(JsonLimits, DepthIsBoundedOutsideStrings)
{
	EXPECT_TRUE(checkJsonDepth("{\"a\":[1,[2,{\"b\":3}]]}", "x.json"));
	const std::string ok = std::string(64, '[') + std::string(64, ']');
	EXPECT_TRUE(checkJsonDepth(ok, "x.json"));
	Status deep = checkJsonDepth("[" + ok + "]", "x.json");
	ASSERT_FALSE(deep);
	EXPECT_EQ(deep.error().code(), ErrorCode::Corrupt);
	EXPECT_EQ(deep.error().message(), "x.json: JSON nested deeper than 64 levels");
	// Brackets inside strings, escaped quotes included, are text, not nesting.
	const std::string inString =
	        "[\"" + std::string(1000, '[') + "\\\"" + std::string(1000, '{') + "\"]";
	EXPECT_TRUE(checkJsonDepth(inString, "x.json"));
	// Closing brackets without openers never make the depth negative.
	EXPECT_FALSE(checkJsonDepth("]]]]" + std::string(65, '['), "x.json"));
	EXPECT_TRUE(checkJsonDepth("[[]]", "x.json", 2));
	EXPECT_FALSE(checkJsonDepth("[[[]]]", "x.json", 2));
}

} // namespace
} // namespace th
