// Aligning corpus takes: the committed fixture takes aligned one at a time and
// many at once in order, and a take without its transcript named in the error.

#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "synth/speech/corpus_alignment.h"
#include "temp_dir.h"

namespace th {
namespace {

const fs::path kFixtureCorpus = fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus";

TEST(CorpusAlignmentTest, AlignsTakesInOrderWithProgress)
{
	Result<Corpus> corpus = Corpus::open(kFixtureCorpus);
	ASSERT_TRUE(corpus) << corpus.error().message();
	Result<std::unique_ptr<ForcedAligner>> aligner = ForcedAligner::create();
	ASSERT_TRUE(aligner) << aligner.error().message();
	const std::vector<std::string> ids = { corpus->info().takes[0], corpus->info().takes[1] };
	std::vector<std::string> seen;
	const std::vector<Result<std::vector<Label>>> out = alignTakes(
	        **aligner, *corpus, ids, 2, [&](int done, int all, const std::string &id) {
		        EXPECT_EQ(all, 2);
		        EXPECT_EQ(done, static_cast<int>(seen.size()) + 1);
		        seen.push_back(id);
	        });
	ASSERT_EQ(out.size(), 2u);
	EXPECT_EQ(seen.size(), 2u);
	for (size_t i = 0; i < out.size(); ++i) {
		ASSERT_TRUE(out[i]) << out[i].error().message();
		Result<std::vector<Label>> one = alignTake(**aligner, *corpus, ids[i]);
		ASSERT_TRUE(one) << one.error().message();
		// Aligned alone or among others, a take gets the same labels.
		ASSERT_EQ(one->size(), out[i]->size());
		EXPECT_GT(one->size(), 4u);
		for (size_t k = 0; k < one->size(); ++k) {
			EXPECT_EQ((*one)[k].name, (*out[i])[k].name) << k;
			EXPECT_EQ((*one)[k].start, (*out[i])[k].start) << k;
			EXPECT_EQ((*one)[k].end, (*out[i])[k].end) << k;
		}
	}
}

TEST(CorpusAlignmentTest, NamesTheTakeWithoutATranscript)
{
	test::TempDir tmp;
	fs::copy(kFixtureCorpus, tmp.path(), fs::copy_options::recursive);
	Result<Corpus> corpus = Corpus::open(tmp.path());
	ASSERT_TRUE(corpus) << corpus.error().message();
	const std::string id = corpus->info().takes[0];
	fs::remove(corpus->takeDir(id) / "transcript.txt");
	Result<std::unique_ptr<ForcedAligner>> aligner = ForcedAligner::create();
	ASSERT_TRUE(aligner) << aligner.error().message();
	Result<std::vector<Label>> r = alignTake(**aligner, *corpus, id);
	ASSERT_FALSE(r);
	EXPECT_NE(r.error().message().find("take " + id), std::string::npos) << r.error().message();
	EXPECT_NE(r.error().message().find("transcript.txt"), std::string::npos)
	        << r.error().message();
}

TEST(CorpusAlignmentTest, AlignCorpusFailsOnlyWhenTheAlignerCannotBeMade)
{
	Result<Corpus> corpus = Corpus::open(kFixtureCorpus);
	ASSERT_TRUE(corpus) << corpus.error().message();
	ForcedAlignerOptions bad;
	bad.modelDir = "/nonexistent/model";
	EXPECT_FALSE(alignCorpus(bad, *corpus, 1, {}));
}

} // namespace
} // namespace th
