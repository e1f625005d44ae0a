// eval align's figures on the committed fixture takes: every take aligned and
// compared with its espeak-ng labels, by class and per take, and a corpus
// whose truth cannot be read named in the error.

#include <gtest/gtest.h>

#include "capture/corpus_layout.h"
#include "synth/speech/alignment_evaluation.h"
#include "temp_dir.h"

namespace th {
namespace {

const fs::path kFixtureCorpus = fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus";

TEST(AlignmentEvaluationTest, ComparesEveryTakeWithItsLabels)
{
	Result<Corpus> corpus = Corpus::open(kFixtureCorpus);
	ASSERT_TRUE(corpus) << corpus.error().message();
	int progress = 0;
	Result<AlignmentEvaluation> e =
	        evaluateAlignment(*corpus, corpus_file::kPhones, {}, 2,
	                          [&](int, int, const std::string &) { ++progress; });
	ASSERT_TRUE(e) << e.error().message();
	const size_t n = corpus->info().takes.size();
	EXPECT_EQ(e->takes, n);
	EXPECT_EQ(e->aligned, static_cast<int>(n));
	EXPECT_EQ(progress, static_cast<int>(n));
	EXPECT_TRUE(e->failures.empty());
	ASSERT_EQ(e->perTake.size(), n);
	EXPECT_EQ(e->perTake.front().id, corpus->info().takes.front());
	// The boundaries of all takes are those of the classes and of the takes.
	size_t byClass = 0, byTake = 0;
	for (const auto &[name, stats] : e->byClass)
		byClass += stats.count;
	for (const TakeAlignmentFigures &t : e->perTake)
		byTake += t.stats.count;
	EXPECT_GT(e->overall.count, 100u);
	EXPECT_EQ(byClass, e->overall.count);
	EXPECT_EQ(byTake, e->overall.count);
	EXPECT_TRUE(e->byClass.count("vowel"));
	EXPECT_LE(e->matchedPhones, e->truthPhones);
	// pocketsphinx on espeak-ng's own voice: most boundaries within 50 ms.
	EXPECT_GT(e->overall.within50, 0.8);
}

TEST(AlignmentEvaluationTest, NamesTheTakeWhoseTruthCannotBeRead)
{
	Result<Corpus> corpus = Corpus::open(kFixtureCorpus);
	ASSERT_TRUE(corpus) << corpus.error().message();
	Result<AlignmentEvaluation> e = evaluateAlignment(*corpus, "missing.lab", {}, 1, {});
	ASSERT_FALSE(e);
	EXPECT_NE(e.error().message().find("take " + corpus->info().takes.front()),
	          std::string::npos)
	        << e.error().message();
	EXPECT_NE(e.error().message().find("missing.lab"), std::string::npos)
	        << e.error().message();
}

TEST(AlignmentEvaluationTest, InnerPausesLeaveOutTheEnds)
{
	const std::vector<Label> l = { { 0, 10, "sil" },
		                       { 10, 20, "m" },
		                       { 20, 30, "sil" },
		                       { 30, 40, "aa" },
		                       { 40, 50, "sil" } };
	EXPECT_EQ(innerPauses(l), 1);
	EXPECT_EQ(innerPauses({}), 0);
}

} // namespace
} // namespace th
