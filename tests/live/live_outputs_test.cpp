// The live process's outputs opened from what the user asked for: each
// target a sink in the documented order, none for an empty one, and the first
// that cannot be opened named in the error.

#include <fstream>

#include <gtest/gtest.h>

#include "live/live_outputs.h"
#include "temp_dir.h"

namespace th {
namespace {

TEST(LiveOutputsTest, OpensASinkForEachTargetInOrder)
{
	test::TempDir tmp;
	Result<std::vector<std::unique_ptr<LiveSink>>> none =
	        openLiveOutputs({}, cv::Size(64, 48), 25, {});
	ASSERT_TRUE(none) << none.error().message();
	EXPECT_TRUE(none->empty());

	LiveOutputs o;
	o.mp4 = (tmp / "live.mp4").string();
	o.frames = (tmp / "frames").string();
	Result<std::vector<std::unique_ptr<LiveSink>>> two =
	        openLiveOutputs(o, cv::Size(64, 48), 25, {});
	ASSERT_TRUE(two) << two.error().message();
	ASSERT_EQ(two->size(), 2u);
	EXPECT_NE((*two)[0]->name().find("live.mp4"), std::string::npos) << (*two)[0]->name();
	EXPECT_EQ((*two)[1]->name(), "--frames " + o.frames);
}

TEST(LiveOutputsTest, NamesTheOutputThatCannotBeOpened)
{
	test::TempDir tmp;
	std::ofstream(tmp / "taken") << "a file, not a folder";
	LiveOutputs o;
	o.frames = (tmp / "taken").string();
	Result<std::vector<std::unique_ptr<LiveSink>>> r =
	        openLiveOutputs(o, cv::Size(64, 48), 25, {});
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find(o.frames), std::string::npos) << r.error().message();
}

} // namespace
} // namespace th
