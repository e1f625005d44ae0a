// The synthesis evaluation on a hand-made corpus whose held-out takes repeat
// sentences of the codebook's: the held-out set, the figures of the synthesiser
// against the baselines, Figure 1, and the errors for a bad holdout or plot take.

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "synth/evaluation.h"
#include "synthesis_fixture.h"
#include "synthetic_face.h"
#include "temp_dir.h"

namespace th {
namespace {

// Eight takes; heldOutIndices(8, 2, 0) holds out takes 2 and 6, which say what
// takes 0 and 1 say.
std::vector<std::vector<Label>> takes()
{
	return {
		test::labels("sil m aa p iy sil"),      test::labels("sil p iy t aa m iy sil"),
		test::labels("sil m aa p iy sil"),      test::labels("sil b aa t iy sil"),
		test::labels("sil t iy m aa b sil"),    test::labels("sil f iy sh aa sil"),
		test::labels("sil p iy t aa m iy sil"), test::labels("sil m iy t aa p sil"),
	};
}

class EvaluationTest : public ::testing::Test
{
protected:
	void SetUp() override
	{
		const FaceModel &model = test::syntheticModel();
		ASSERT_TRUE(test::writeCorpus(tmp_ / "corpus", model,
		                              test::SyntheticTalker::forModel(model), takes()));
		Result<Corpus> c = Corpus::open(tmp_ / "corpus");
		ASSERT_TRUE(c) << c.error().message();
		corpus_.emplace(std::move(*c));
	}

	test::TempDir tmp_;
	std::optional<Corpus> corpus_;
};

TEST(HeldOutIndicesTest, SpreadsOverTheCorpusAndShifts)
{
	EXPECT_EQ(heldOutIndices(8, 2, 0), (std::vector<size_t>{ 2, 6 }));
	EXPECT_EQ(heldOutIndices(8, 2, 3), (std::vector<size_t>{ 5, 1 }));
	EXPECT_EQ(heldOutIndices(10, 5, 0), (std::vector<size_t>{ 1, 3, 5, 7, 9 }));
}

TEST_F(EvaluationTest, SynthesisBeatsThePhoneMeanOnRepeatedSentences)
{
	SynthesisEvaluationOptions o;
	o.holdout = 2;
	o.synthesis.fps = test::kTestFps;
	o.plot = true;
	Result<SynthesisEvaluation> e = evaluateSynthesis(*corpus_, test::syntheticModel(), o);
	ASSERT_TRUE(e) << e.error().message();
	const std::vector<std::string> &ids = corpus_->info().takes;
	EXPECT_EQ(e->heldOut, (std::vector<std::string>{ ids[2], ids[6] }));
	EXPECT_EQ(e->codebookTakes, 6u);
	ASSERT_EQ(e->perTake.size(), 2u);
	EXPECT_EQ(e->perTake[0].id, ids[2]);
	EXPECT_GT(e->perTake[0].frames, 0u);
	EXPECT_EQ(e->shapeParamsAveraged, 3);
	EXPECT_EQ(e->synth.shapeRmsePer.size(), 3u);
	EXPECT_TRUE(std::isfinite(e->synth.shapeRmse));
	EXPECT_LT(e->synth.shapeRmse, e->phoneMean.shapeRmse);
	EXPECT_GT(e->synth.shapeR, e->phoneMean.shapeR);
	EXPECT_LT(e->synth.landmarkRmsePx, e->phoneMean.landmarkRmsePx);
	// The procedural face has 22 points, not the iBUG markup: no mouth figures.
	EXPECT_TRUE(e->shapeModes.empty());
	EXPECT_TRUE(std::isnan(e->synth.mouthShapeRmse));
	EXPECT_FALSE(e->figure.empty());
}

TEST_F(EvaluationTest, ScoresTheSynthesiserWithEachStepChanged)
{
	SynthesisEvaluationOptions o;
	o.holdout = 2;
	o.synthesis.fps = test::kTestFps;
	Result<SynthesisEvaluation> e = evaluateSynthesis(*corpus_, test::syntheticModel(), o);
	ASSERT_TRUE(e) << e.error().message();
	std::vector<std::string> names;
	for (const SynthesisVariant &v : e->variants)
		names.push_back(v.name);
	ASSERT_EQ(names, (std::vector<std::string>{ "single_unit_smoothed", "unsmoothed",
	                                            "frame_rate_sampling", "equal_weights" }));
	const SynthesisOptions &d = o.synthesis;
	EXPECT_EQ(e->variants[0].options.units, 1);
	EXPECT_EQ(e->variants[0].options.smoothingHz, d.smoothingHz);
	EXPECT_EQ(e->variants[1].options.smoothingHz, 0.0);
	EXPECT_EQ(e->variants[1].options.units, d.units);
	EXPECT_EQ(e->variants[2].options.samplesPerFrame, 1);
	EXPECT_EQ(e->variants[3].options.closureWeight, 1.0);
	for (const SynthesisVariant &v : e->variants) {
		EXPECT_TRUE(std::isfinite(v.figures.shapeRmse)) << v.name;
		// Every variant still beats the context-free mean on these takes.
		EXPECT_LT(v.figures.shapeRmse, e->phoneMean.shapeRmse) << v.name;
	}
	// Sampling once a frame is what the default's alternative is.
	o.synthesis.samplesPerFrame = 1;
	e = evaluateSynthesis(*corpus_, test::syntheticModel(), o);
	ASSERT_TRUE(e) << e.error().message();
	EXPECT_EQ(e->variants[2].name, "fine_sampling");
	EXPECT_GT(e->variants[2].options.samplesPerFrame, 1);
	// The procedural face has no inner lips: no closure figures.
	EXPECT_EQ(e->synth.bilabial.phones, 0u);
	EXPECT_EQ(e->truthBilabial.phones, 0u);
	EXPECT_EQ(e->trackedBilabial.phones, 0u);
}

TEST_F(EvaluationTest, RefusesAHoldoutThatLeavesNoCodebook)
{
	SynthesisEvaluationOptions o;
	o.holdout = 8;
	Result<SynthesisEvaluation> e = evaluateSynthesis(*corpus_, test::syntheticModel(), o);
	ASSERT_FALSE(e);
	EXPECT_EQ(e.error().code(), ErrorCode::InvalidArgument);
	o.holdout = 0;
	EXPECT_FALSE(evaluateSynthesis(*corpus_, test::syntheticModel(), o));
}

TEST_F(EvaluationTest, RefusesAPlotTakeNotHeldOut)
{
	SynthesisEvaluationOptions o;
	o.holdout = 2;
	o.synthesis.fps = test::kTestFps;
	o.plot = true;
	o.plotTake = corpus_->info().takes[0];
	Result<SynthesisEvaluation> e = evaluateSynthesis(*corpus_, test::syntheticModel(), o);
	ASSERT_FALSE(e);
	EXPECT_NE(e.error().message().find(o.plotTake), std::string::npos);
}

} // namespace
} // namespace th
