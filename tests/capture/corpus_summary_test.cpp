// corpus info's figures on the committed fixture corpus, and a take not yet
// labelled counted as such.

#include <gtest/gtest.h>

#include "capture/corpus_layout.h"
#include "capture/corpus_summary.h"
#include "temp_dir.h"

namespace th {
namespace {

const fs::path kFixtureCorpus = fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus";

TEST(CorpusSummaryTest, CountsTakesFramesPhonesAndDiphones)
{
	Result<Corpus> corpus = Corpus::open(kFixtureCorpus);
	ASSERT_TRUE(corpus) << corpus.error().message();
	Result<CorpusSummary> s = summariseCorpus(*corpus);
	ASSERT_TRUE(s) << s.error().message();
	EXPECT_EQ(s->takes, corpus->info().takes.size());
	EXPECT_EQ(s->labelledTakes, s->takes);
	EXPECT_EQ(s->incompleteTakes, 0u);
	int64_t frames = 0;
	for (const std::string &id : corpus->info().takes)
		frames += corpus->readTake(id)->frameCount;
	EXPECT_EQ(s->frames, frames);
	EXPECT_GT(s->seconds, 0);
	size_t counted = 0;
	for (const auto &[p, n] : s->phones) {
		EXPECT_NE(p, "sil");
		counted += n;
	}
	EXPECT_EQ(counted, s->spokenPhones);
	EXPECT_GT(s->diphones, s->phones.size());
}

TEST(CorpusSummaryTest, ATakeWithoutLabelsIsNotLabelled)
{
	test::TempDir tmp;
	fs::copy(kFixtureCorpus, tmp.path(), fs::copy_options::recursive);
	Result<Corpus> corpus = Corpus::open(tmp.path());
	ASSERT_TRUE(corpus) << corpus.error().message();
	Result<CorpusSummary> before = summariseCorpus(*corpus);
	ASSERT_TRUE(before);
	fs::remove(corpus->takeDir(corpus->info().takes[0]) / corpus_file::kPhones);
	Result<CorpusSummary> after = summariseCorpus(*corpus);
	ASSERT_TRUE(after) << after.error().message();
	EXPECT_EQ(after->labelledTakes, before->labelledTakes - 1);
	EXPECT_LT(after->spokenPhones, before->spokenPhones);
	EXPECT_EQ(after->frames, before->frames);
}

} // namespace
} // namespace th
