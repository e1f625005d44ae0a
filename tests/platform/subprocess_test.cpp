// runProgram: a program run to its end, its output in the log, its failure
// named.

#include <gtest/gtest.h>

#include "platform/file.h"
#include "platform/subprocess.h"
#include "temp_dir.h"

namespace th {
namespace {

TEST(RunProgram, ItsOutputGoesToTheLogAndSuccessIsOk)
{
	test::TempDir dir;
	const std::vector<std::string> argv = { "/bin/sh", "-c", "echo out; echo err >&2" };
	ASSERT_TRUE(runProgram(argv, dir / "log"));
	// A second run appends.
	ASSERT_TRUE(runProgram(argv, dir / "log"));
	Result<std::string> log = readFile(dir / "log");
	ASSERT_TRUE(log);
	EXPECT_EQ(*log, "out\nerr\nout\nerr\n");
}

TEST(RunProgram, AFailureNamesTheProgramHowItEndedAndTheLog)
{
	test::TempDir dir;
	Status s = runProgram(std::vector<std::string>{ "/bin/sh", "-c", "exit 3" }, dir / "log");
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::Io);
	EXPECT_NE(s.error().message().find("/bin/sh"), std::string::npos);
	EXPECT_NE(s.error().message().find("exit status 3"), std::string::npos);
	EXPECT_NE(s.error().message().find((dir / "log").string()), std::string::npos);

	s = runProgram(std::vector<std::string>{ "/bin/sh", "-c", "kill -9 $$" }, dir / "log");
	ASSERT_FALSE(s);
	EXPECT_NE(s.error().message().find("signal 9"), std::string::npos) << s.error().message();
}

TEST(RunProgram, AMissingProgramIsNotFoundAndStdinIsNeverOurs)
{
	test::TempDir dir;
	Status s = runProgram(std::vector<std::string>{ (dir / "nothing").string() }, dir / "log");
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::NotFound);
	EXPECT_FALSE(runProgram(std::vector<std::string>{}, dir / "log"));
	// A program reading its standard input gets end of file at once, never
	// the terminal: `cat` ends.
	ASSERT_TRUE(runProgram(std::vector<std::string>{ "/bin/cat" }, dir / "log"));
}

} // namespace
} // namespace th
