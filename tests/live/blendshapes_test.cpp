#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "fixtures/face/talking_face.h"
#include "live/blendshapes.h"
#include "platform/htk_label.h"
#include "tracking/shape_model.h"

namespace th {
namespace {

// Takes of the synthetic talker, with what the generator knows of every frame.
struct Truth {
	std::vector<ShapeVector> shapes; // image pixels
	std::vector<double> jawOpen;     // the generator's jaw opening, 0..1
	std::vector<double> blink;       // the generator's lid closure, 0..1
};

// The twelve committed takes' phone timings, spoken by the generator's talker with
// frequent blinks (30 a minute) so that a few seconds hold several of them.
const Truth &fixtureTruth()
{
	static const Truth truth = [] {
		Truth t;
		TalkingFaceOptions options;
		options.blinksPerMinute = 30.0;
		FaceShape shape;
		ShapeVector lm(2 * TalkingFace::kNumPoints);
		for (int take = 1; take <= 12; ++take) {
			char name[16];
			std::snprintf(name, sizeof(name), "s%04d", take);
			const std::string path = std::string(TH_SOURCE_DIR) +
			                         "/fixtures/corpus/takes/" + name + "/phones.lab";
			auto phones = readHtkLabels(path);
			if (!phones.ok()) {
				ADD_FAILURE() << phones.error().message();
				continue;
			}
			const double seconds = phones->back().endSeconds();
			const int frames = static_cast<int>(seconds * options.fps);
			TalkingFace face(options, static_cast<uint64_t>(100 + take));
			face.plan(*phones, frames);
			for (int f = 0; f < frames; ++f) {
				// The landmarks render() would write, without drawing the image.
				face.geometry().compute(face.articulation(f), face.blink(f),
				                        face.pose(f), shape);
				for (int p = 0; p < TalkingFace::kNumPoints; ++p) {
					lm[2 * p] = shape.points[static_cast<size_t>(p)].x;
					lm[2 * p + 1] = shape.points[static_cast<size_t>(p)].y;
				}
				t.shapes.push_back(lm);
				t.jawOpen.push_back(face.articulation(f)[Articulator::JawOpen]);
				t.blink.push_back(face.blink(f));
			}
		}
		return t;
	}();
	return truth;
}

// The speaker's model, trained as `train` is: on 30 frames spread over the takes.
const ShapeModel &fixtureModel()
{
	static const ShapeModel model = [] {
		const Truth &t = fixtureTruth();
		std::vector<ShapeVector> training;
		for (size_t i = 0; i < 30 && !t.shapes.empty(); ++i)
			training.push_back(t.shapes[i * t.shapes.size() / 30]);
		auto m = ShapeModel::train(training, { .varianceShare = 0.98 });
		EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message());
		return m.ok() ? *m : ShapeModel{};
	}();
	return model;
}

double correlation(const std::vector<double> &a, const std::vector<double> &b)
{
	const double n = static_cast<double>(a.size());
	double ma = 0, mb = 0;
	for (size_t i = 0; i < a.size(); ++i) {
		ma += a[i] / n;
		mb += b[i] / n;
	}
	double sab = 0, saa = 0, sbb = 0;
	for (size_t i = 0; i < a.size(); ++i) {
		sab += (a[i] - ma) * (b[i] - mb);
		saa += (a[i] - ma) * (a[i] - ma);
		sbb += (b[i] - mb) * (b[i] - mb);
	}
	return sab / std::sqrt(saa * sbb);
}

struct BlinkScore {
	int truePositives = 0;
	int falsePositives = 0;
	int falseNegatives = 0;
	double precision() const
	{
		return truePositives / std::max(1.0, double(truePositives + falsePositives));
	}
	double recall() const
	{
		return truePositives / std::max(1.0, double(truePositives + falseNegatives));
	}
};

// jawOpen against the true jaw opening, and both eyes' blinks against the true
// closure (a blink frame: closure above one half), over every frame of the takes;
// `reconstruct` first passes each shape through the model (pose and b_s), as the
// tracker's landmarks are.
void score(bool reconstruct, double &r, BlinkScore &blinks)
{
	const Truth &t = fixtureTruth();
	const ShapeModel &model = fixtureModel();
	auto estimator = BlendshapeEstimator::fromShapeModel(model);
	ASSERT_TRUE(estimator.ok()) << estimator.error().message();
	std::vector<double> jaw;
	Eigen::VectorXd bs;
	SimilarityTransform pose;
	for (size_t i = 0; i < t.shapes.size(); ++i) {
		ShapeVector shape = t.shapes[i];
		if (reconstruct) {
			model.project(shape, bs, pose);
			shape = model.instance(bs);
		}
		BlendshapeWeights w;
		ASSERT_TRUE(estimator->estimate(shape, w).ok());
		jaw.push_back(w[Blendshape::JawOpen]);
		const bool truth = t.blink[i] > 0.5;
		for (Blendshape eye : { Blendshape::EyeBlinkLeft, Blendshape::EyeBlinkRight }) {
			const bool found = w[eye] > 0.5f;
			blinks.truePositives += truth && found;
			blinks.falsePositives += !truth && found;
			blinks.falseNegatives += truth && !found;
		}
	}
	r = correlation(jaw, t.jawOpen);
}

TEST(Blendshapes, JawOpenFollowsTheTrueJawAndBlinksAreFound)
{
	const Truth &t = fixtureTruth();
	ASSERT_GT(t.shapes.size(), 400u);
	int blinkFrames = 0;
	for (double b : t.blink)
		blinkFrames += b > 0.5;
	ASSERT_GT(blinkFrames, 3) << "the takes must hold blinks";
	for (bool reconstruct : { false, true }) {
		double r = 0;
		BlinkScore blinks;
		score(reconstruct, r, blinks);
		std::printf("%s landmarks, %zu frames: jawOpen r = %.4f; eyeBlink precision %.3f "
		            "recall %.3f (%d blink frames per eye)\n",
		            reconstruct ? "model-reconstructed" : "true", t.shapes.size(), r,
		            blinks.precision(), blinks.recall(), blinkFrames);
		EXPECT_GE(r, 0.9);
		EXPECT_GE(blinks.precision(), 0.9);
		EXPECT_GE(blinks.recall(), 0.9);
	}
}

TEST(Blendshapes, TheMeanFaceIsNeutral)
{
	auto estimator = BlendshapeEstimator::fromShapeModel(fixtureModel());
	ASSERT_TRUE(estimator.ok());
	BlendshapeWeights w;
	ASSERT_TRUE(estimator->estimate(fixtureModel().mean(), w).ok());
	for (int i = 0; i < kNumBlendshapes; ++i) {
		const auto s = static_cast<Blendshape>(i);
		if (s == Blendshape::JawOpen)
			EXPECT_GT(w[s], 0.1f) << "the mean of speech is a half-open jaw";
		else
			EXPECT_EQ(w[s], 0.0f) << blendshapeName(s);
	}
}

// Moving points of the mean face moves the matching coefficient, on the
// subject's side (the subject's left is the image's right).
TEST(Blendshapes, EditsOfTheMeanFaceMoveTheirCoefficient)
{
	auto estimator = BlendshapeEstimator::fromShapeModel(fixtureModel());
	ASSERT_TRUE(estimator.ok());
	const ShapeVector mean = fixtureModel().mean();
	const double iod =
	        std::hypot(mean[2 * 45] - mean[2 * 36], mean[2 * 45 + 1] - mean[2 * 36 + 1]);
	auto moved = [&](std::initializer_list<int> points, double dx, double dy) {
		ShapeVector s = mean;
		for (int p : points) {
			s[2 * p] += dx * iod;
			s[2 * p + 1] += dy * iod;
		}
		BlendshapeWeights w;
		EXPECT_TRUE(estimator->estimate(s, w).ok());
		return w;
	};
	BlendshapeWeights w = moved({ 54 }, 0.0, -0.1);
	EXPECT_GT(w[Blendshape::MouthSmileLeft], 0.5f);
	EXPECT_EQ(w[Blendshape::MouthSmileRight], 0.0f);
	w = moved({ 48 }, -0.1, 0.0);
	EXPECT_GT(w[Blendshape::MouthStretchRight], 0.5f);
	EXPECT_EQ(w[Blendshape::MouthStretchLeft], 0.0f);
	w = moved({ 21, 22 }, 0.0, -0.1);
	EXPECT_GT(w[Blendshape::BrowInnerUp], 0.5f);
	w = moved({ 22, 23, 24, 25, 26 }, 0.0, 0.1);
	EXPECT_GT(w[Blendshape::BrowDownLeft], 0.5f);
	EXPECT_EQ(w[Blendshape::BrowDownRight], 0.0f);
	w = moved({ 8, 7, 9, 57, 58, 56, 66, 65, 67 }, 0.0, 0.3);
	EXPECT_GT(w[Blendshape::JawOpen], 0.9f);
	w = moved({ 8, 7, 9 }, 0.0, 0.3); // the jaw drops, the lips stay together
	EXPECT_GT(w[Blendshape::MouthClose], 0.3f);
	w = moved({ 54, 64 }, -0.1, 0.0);
	EXPECT_GT(w[Blendshape::MouthPucker] + w[Blendshape::MouthFunnel], 0.5f);
	w = moved({ 52, 53, 56, 55 }, 0.0, 0.0);
	EXPECT_EQ(w[Blendshape::MouthPressLeft], 0.0f);
}

TEST(Blendshapes, BadShapesAreErrors)
{
	auto estimator = BlendshapeEstimator::fromShapeModel(fixtureModel());
	ASSERT_TRUE(estimator.ok());
	BlendshapeWeights w;
	w[Blendshape::JawOpen] = 0.25f;
	const std::vector<double> short_(10, 0.0);
	Status s = estimator->estimate(short_, w);
	ASSERT_FALSE(s.ok());
	EXPECT_NE(s.error().message().find("68-point"), std::string::npos);
	const std::vector<double> flat(136, 1.0);
	EXPECT_FALSE(estimator->estimate(flat, w).ok());
	EXPECT_EQ(w[Blendshape::JawOpen], 0.25f);

	auto fewPoints = ShapeModel::train({ ShapeVector::Random(10), ShapeVector::Random(10),
	                                     ShapeVector::Random(10), ShapeVector::Random(10) });
	ASSERT_TRUE(fewPoints.ok());
	EXPECT_FALSE(BlendshapeEstimator::fromShapeModel(*fewPoints).ok());
}

TEST(Blendshapes, NamesAreArkits)
{
	EXPECT_STREQ(blendshapeName(Blendshape::JawOpen), "jawOpen");
	EXPECT_STREQ(blendshapeName(Blendshape::EyeBlinkLeft), "eyeBlinkLeft");
	EXPECT_STREQ(blendshapeName(Blendshape::BrowDownRight), "browDownRight");
	for (int i = 0; i < kNumBlendshapes; ++i)
		EXPECT_STRNE(blendshapeName(static_cast<Blendshape>(i)), "?");
}

} // namespace
} // namespace th
