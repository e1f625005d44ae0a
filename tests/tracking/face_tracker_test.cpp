#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "synthetic_face.h"
#include "tracking/face_tracker.h"
#include "tracking/landmark_predictor.h"

namespace th {
namespace {

// Frame k of a short take: the head drifts and turns a little while the mouth opens.
test::FaceParams frameParams(int k)
{
	test::FaceParams p;
	p.mouthOpen = k / 9.0;
	p.mouthWidth = 0.5 - 0.1 * k;
	p.brow = 0.1 * k - 0.4;
	p.scale = 24 + 0.1 * k;
	p.angle = (0.3 * k - 1) * std::numbers::pi / 180;
	p.cx = 78 + 1.0 * k;
	p.cy = 81 - 0.5 * k;
	return p;
}

// Places the face where the test says, as a detector would.
class BoxDetector : public FaceDetector
{
public:
	explicit BoxDetector(std::vector<FaceBox> boxes) : boxes_(std::move(boxes)) {}
	std::vector<FaceBox> detect(const cv::Mat &) override
	{
		++calls;
		return boxes_;
	}
	int calls = 0;

private:
	std::vector<FaceBox> boxes_;
};

TEST(FaceTracker, TracksASyntheticTake)
{
	const FaceModel &m = test::syntheticModel();
	FaceTracker tracker(m, nullptr);
	for (int k = 0; k < 10; ++k) {
		const test::FaceParams p = frameParams(k);
		const TrackResult &r = tracker.track(test::renderFace(p));
		ASSERT_TRUE(r.shape.allFinite()) << "frame " << k;
		EXPECT_TRUE(std::isfinite(r.residual));
		EXPECT_GT(r.confidence, 0.5) << "frame " << k;
		EXPECT_LE(r.confidence, 1.0);
		EXPECT_LT(test::rmsPointError(r.shape, test::faceLandmarks(p)), 0.6)
		        << "frame " << k;
		// Only the first frame starts from the prior; the others follow the last fit.
		EXPECT_EQ(r.reinitialised, k == 0) << "frame " << k;
		EXPECT_FALSE(r.detected);
		EXPECT_GT(r.iterations, 0);
	}
	tracker.reset();
	EXPECT_TRUE(tracker.track(test::renderFace(frameParams(9))).reinitialised);
}

TEST(FaceTracker, ABlankFrameIsLowConfidenceNotACrash)
{
	const FaceModel &m = test::syntheticModel();
	FaceTracker tracker(m, nullptr);
	const cv::Mat blank(test::kImageSize, test::kImageSize, CV_8UC3, cv::Scalar::all(128));
	for (int k = 0; k < 3; ++k) {
		const TrackResult &r = tracker.track(blank);
		EXPECT_TRUE(r.shape.allFinite());
		EXPECT_TRUE(std::isfinite(r.residual));
		EXPECT_TRUE(std::isfinite(r.confidence));
		EXPECT_LT(r.confidence, TrackerOptions{}.minConfidence) << "frame " << k;
		// Lost: every frame starts again.
		EXPECT_TRUE(r.reinitialised);
	}
	// And the tracker recovers when the face comes back.
	const TrackResult &r = tracker.track(test::renderFace(frameParams(0)));
	EXPECT_GT(r.confidence, 0.5);
	EXPECT_LT(test::rmsPointError(r.shape, test::faceLandmarks(frameParams(0))), 0.5);
}

TEST(FaceTracker, ConfidenceJudgesImplausibleShapes)
{
	const FaceModel &m = test::syntheticModel();
	FaceTracker tracker(m, nullptr);
	const ShapeVector mean = m.meanPose().apply(m.shape().mean());
	const double ref = m.fitLevels()[0].residualScale;
	EXPECT_NEAR(tracker.confidence(mean, ref), 1.0, 1e-12);
	EXPECT_LT(tracker.confidence(mean, 4 * ref), 0.1);
	// Collapsed, exploded or upside down: lost whatever the residual.
	EXPECT_EQ(tracker.confidence(test::perturb(mean, 0.3, 0, 0, 0), 0), 0);
	EXPECT_EQ(tracker.confidence(test::perturb(mean, 3, 0, 0, 0), 0), 0);
	EXPECT_EQ(tracker.confidence(test::perturb(mean, 1, 180, 0, 0), 0), 0);
	ShapeVector nan = mean;
	nan[3] = std::nan("");
	EXPECT_EQ(tracker.confidence(nan, 0), 0);
}

TEST(FaceTracker, ReinitialisesFromTheDetector)
{
	// The face is far from where the training faces sat: only the detector's box
	// gets the fit there.
	FaceModel m = test::syntheticModel();
	test::FaceParams p = frameParams(3);
	p.cx += 30;
	p.cy -= 25;
	const ShapeVector truth = test::faceLandmarks(p);
	const Eigen::Vector2d c = shapeCentroid(truth);
	const FaceBox box{ c.x() - 30, c.y() - 30, 60, 60, 1.0 };
	BoxPrior prior;
	prior.scale = m.meanScale() / 60;
	prior.rotation = m.meanPose().angle();
	prior.samples = 1;
	m.setBoxPrior(prior);
	auto detector = std::make_unique<BoxDetector>(std::vector<FaceBox>{ box });
	BoxDetector &d = *detector;
	FaceTracker tracker(m, std::move(detector));
	const TrackResult &r = tracker.track(test::renderFace(p));
	EXPECT_EQ(d.calls, 1);
	EXPECT_TRUE(r.reinitialised);
	EXPECT_TRUE(r.detected);
	EXPECT_GT(r.confidence, 0.5);
	EXPECT_LT(test::rmsPointError(r.shape, truth), 0.5);
	// Tracking on, the detector is not asked again.
	tracker.track(test::renderFace(p));
	EXPECT_EQ(d.calls, 1);
}

TEST(FaceTracker, RestartsFromTheLandmarkPredictorWhereTheBoxPriorMisleads)
{
	Result<std::shared_ptr<const LandmarkPredictor>> predictor = LandmarkPredictor::shared();
	if (!predictor)
		GTEST_SKIP() << predictor.error().message();
	// Without the fitter's ring outside the outline, which widens the fit's
	// reach enough that the box prior below does not mislead it.
	const test::FaceSet set = test::trainingFaces();
	FaceModelOptions o = test::syntheticModelOptions();
	o.fitBorder = 0;
	Result<FaceModel> trained = FaceModel::train(set.images, set.shapes, o);
	ASSERT_TRUE(trained) << trained.error().message();
	FaceModel m = std::move(*trained);
	// A detector that boxes each face around its landmarks, for training the
	// mapping as for the restart.
	struct AroundShape : FaceDetector {
		std::vector<ShapeVector> shapes;
		size_t next = 0;
		std::vector<FaceBox> detect(const cv::Mat &) override
		{
			return { boxAroundShape(shapes[next++ % shapes.size()]) };
		}
	} training;
	training.shapes = set.shapes;
	Result<MarkupMapping> mapping =
	        learnPredictorMapping(training, **predictor, set.images, set.shapes);
	ASSERT_TRUE(mapping) << mapping.error().message();
	m.setPredictorMapping(*mapping);

	// Away from where the training faces sat, so that the mean pose's start
	// does not find it either.
	test::FaceParams p = frameParams(3);
	p.cx += 30;
	p.cy -= 25;
	const ShapeVector truth = test::faceLandmarks(p);
	// A box prior that puts the mean face at two thirds of its size and off to
	// one side: the fit from there does not find the face.
	BoxPrior prior;
	prior.scale = 0.66 * m.meanScale() / boxAroundShape(truth).width;
	prior.dx = 0.25;
	prior.rotation = m.meanPose().angle();
	prior.samples = 1;
	m.setBoxPrior(prior);
	const cv::Mat frame = test::renderFace(p);
	auto boxes = std::vector<FaceBox>{ boxAroundShape(truth) };

	FaceTracker alone(m, std::make_unique<BoxDetector>(boxes));
	const double aloneError = test::rmsPointError(alone.track(frame).shape, truth);
	// The predictor is used only when asked for.
	FaceTracker notAsked(m, std::make_unique<BoxDetector>(boxes), {}, *predictor);
	EXPECT_NEAR(test::rmsPointError(notAsked.track(frame).shape, truth), aloneError, 1e-9);
	TrackerOptions options;
	options.predictorRestart = true;
	FaceTracker helped(m, std::make_unique<BoxDetector>(boxes), options, *predictor);
	const TrackResult &r = helped.track(frame);
	const double helpedError = test::rmsPointError(r.shape, truth);
	std::printf("restart from the box prior alone %.3f px, with the predictor %.3f px\n",
	            aloneError, helpedError);
	EXPECT_TRUE(r.reinitialised);
	EXPECT_GT(r.confidence, 0.5);
	EXPECT_LT(helpedError, 0.5);
	EXPECT_GT(aloneError, 2.0);
}

} // namespace
} // namespace th
