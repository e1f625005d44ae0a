#include <cmath>

#include <gtest/gtest.h>

#include "synthetic_face.h"
#include "temp_dir.h"
#include "tracking/face_detector.h"
#include "tracking/landmark_predictor.h"

namespace th {
namespace {

// Returns the next scripted list of boxes on every call.
class ScriptedDetector : public FaceDetector
{
public:
	explicit ScriptedDetector(std::vector<std::vector<FaceBox>> script)
	        : script_(std::move(script))
	{}
	std::vector<FaceBox> detect(const cv::Mat &) override
	{
		return calls_ < script_.size() ? script_[calls_++] : std::vector<FaceBox>{};
	}

private:
	std::vector<std::vector<FaceBox>> script_;
	size_t calls_ = 0;
};

TEST(BoxPrior, LearnsWhereTheBoxPutsTheFace)
{
	const FaceModel &m = test::syntheticModel();
	const test::FaceSet set = test::trainingFaces();
	// Boxes 2.5 pose scales wide, their centre 0.1 widths above the centroid, and a
	// decoy box elsewhere that does not hold the face.
	std::vector<std::vector<FaceBox>> script;
	std::vector<FaceBox> boxes;
	double angles = 0;
	for (const ShapeVector &s : set.shapes) {
		Eigen::VectorXd bs;
		SimilarityTransform pose;
		m.shape().project(s, bs, pose);
		angles += pose.angle();
		const Eigen::Vector2d c = shapeCentroid(s);
		const double w = 2.5 * pose.scale();
		const FaceBox box{ c.x() - w / 2, c.y() - 0.1 * w - w / 2, w, w, 1.0 };
		boxes.push_back(box);
		script.push_back({ FaceBox{ 0, 0, 10, 10, 2.0 }, box });
	}
	ScriptedDetector detector(script);
	Result<BoxPrior> prior = learnBoxPrior(detector, m, set.images, set.shapes);
	ASSERT_TRUE(prior) << prior.error().message();
	EXPECT_EQ(prior->samples, static_cast<int>(set.shapes.size()));
	EXPECT_NEAR(prior->scale, 1 / 2.5, 1e-12);
	EXPECT_NEAR(prior->dx, 0, 1e-12);
	EXPECT_NEAR(prior->dy, 0.1, 1e-12);
	EXPECT_NEAR(prior->rotation, angles / static_cast<double>(set.shapes.size()), 1e-12);
	// The mean shape placed in each box sits on that face, at its scale.
	for (size_t i = 0; i < boxes.size(); ++i) {
		const ShapeVector placed = shapeFromBox(m, *prior, boxes[i]);
		ASSERT_EQ(placed.size(), set.shapes[i].size());
		EXPECT_LT((shapeCentroid(placed) - shapeCentroid(set.shapes[i])).norm(), 1e-9) << i;
		EXPECT_NEAR(shapeRmsRadius(placed), boxes[i].width / 2.5, 1e-9) << i;
	}
}

TEST(BoxPrior, FailsWhenNoFaceIsFound)
{
	const FaceModel &m = test::syntheticModel();
	const test::FaceSet set = test::trainingFaces(3);
	ScriptedDetector nothing({});
	Result<BoxPrior> r = learnBoxPrior(nothing, m, set.images, set.shapes);
	ASSERT_FALSE(r);
	EXPECT_EQ(r.error().code(), ErrorCode::NotFound);
	// Boxes that miss the faces count as nothing.
	ScriptedDetector misses(
	        { { FaceBox{ 0, 0, 20, 20, 1 } }, { FaceBox{ 140, 140, 20, 20, 1 } }, {} });
	EXPECT_FALSE(learnBoxPrior(misses, m, set.images, set.shapes));
}

TEST(DlibFaceDetector, FindsNoFaceInABlankImageAndLeavesItAlone)
{
	std::unique_ptr<DlibFaceDetector> d = DlibFaceDetector::create();
	ASSERT_TRUE(d);
	const cv::Mat grey(120, 160, CV_8UC1, cv::Scalar::all(90));
	EXPECT_TRUE(d->detect(grey).empty());
	// A colour frame after a grey one of the same size is converted into the
	// detector's own buffer, not into the grey frame it saw last.
	const cv::Mat blank(120, 160, CV_8UC3, cv::Scalar(200, 10, 10));
	EXPECT_TRUE(d->detect(blank).empty());
	EXPECT_EQ(cv::countNonZero(grey != 90), 0);
}

TEST(LandmarkPredictor, RefusesMissingAndForeignFiles)
{
	test::TempDir dir;
	Result<std::unique_ptr<LandmarkPredictor>> missing =
	        LandmarkPredictor::load(dir / "none.dat");
	ASSERT_FALSE(missing);
	EXPECT_EQ(missing.error().code(), ErrorCode::NotFound);
	EXPECT_NE(missing.error().message().find((dir / "none.dat").string()), std::string::npos);
	test::writeText(dir / "junk.dat", "this is not a dlib shape predictor");
	Result<std::unique_ptr<LandmarkPredictor>> junk = LandmarkPredictor::load(dir / "junk.dat");
	ASSERT_FALSE(junk);
	EXPECT_EQ(junk.error().code(), ErrorCode::Corrupt);
	EXPECT_NE(junk.error().message().find((dir / "junk.dat").string()), std::string::npos);
}

TEST(LandmarkPredictor, BoxAroundShape)
{
	ShapeVector s(6);
	s << 10, 20, 30, 5, 15, 40;
	const FaceBox b = boxAroundShape(s);
	EXPECT_EQ(b.x, 10);
	EXPECT_EQ(b.y, 5);
	EXPECT_EQ(b.width, 20);
	EXPECT_EQ(b.height, 35);
}

} // namespace
} // namespace th
