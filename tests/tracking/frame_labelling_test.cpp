// The label pipeline on a committed fixture take: the frames chosen, written
// with a contact sheet, and a rerun that keeps what the user wrote.

#include <string>

#include <gtest/gtest.h>

#include "capture/corpus_layout.h"
#include "platform/pts.h"
#include "temp_dir.h"
#include "tracking/frame_labelling.h"

namespace th {
namespace {

const fs::path kCorpus = fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus";

int countFiles(const fs::path &dir, const std::string &ext)
{
	int n = 0;
	for (const fs::directory_entry &e : fs::directory_iterator(dir))
		n += e.path().extension() == ext;
	return n;
}

TEST(FrameLabellingTest, ChoosesWritesAndKeepsTheUsersLabels)
{
	test::TempDir dir;
	LabellingOptions options;
	options.count = 4;
	options.proposals = false; // dlib's 100 MB predictor is for the end-to-end test
	Result<LabellingReport> r = labelVideo(takeUri(kCorpus, "s0001"), dir / "lab", options);
	ASSERT_TRUE(r) << r.error().message();
	EXPECT_EQ(r->frames, 42);
	EXPECT_EQ(r->chosen, 4);
	EXPECT_EQ(r->proposed, 0);
	EXPECT_EQ(countFiles(dir / "lab", ".png"), 5) << "4 frames and the contact sheet";
	EXPECT_TRUE(fs::exists(r->contactSheet));

	// The user labels one of the frames; a rerun choosing fewer keeps it.
	std::string first;
	for (const fs::directory_entry &e : fs::directory_iterator(dir / "lab"))
		if (e.path().filename().string().starts_with("frame_") && first.empty())
			first = e.path().stem().string();
	ASSERT_FALSE(first.empty());
	ASSERT_TRUE(writePts(dir / "lab" / (first + ".pts"), std::vector<double>{ 1, 2, 3, 4 }));
	options.count = 3;
	r = labelVideo(takeUri(kCorpus, "s0001"), dir / "lab", options);
	ASSERT_TRUE(r) << r.error().message();
	EXPECT_EQ(r->kept, std::vector<std::string>{ first + ".pts" });
	EXPECT_TRUE(fs::exists(dir / "lab" / (first + ".png")));
	EXPECT_FALSE(labelVideo(takeUri(kCorpus, "nothere"), dir / "lab", options));
}

} // namespace
} // namespace th
