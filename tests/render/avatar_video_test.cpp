// AvatarVideo: the default avatar for a model made, drawn at the asked size, an
// avatar file that cannot be read named in the error, and the synthesis pose.

#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "render/avatar_video.h"
#include "render/egl_context.h"
#include "render/frame_sink.h"
#include "synthetic_face.h"

namespace th {
namespace {

// The default avatar for `model` at 96x64.
Result<std::unique_ptr<AvatarVideo>> smallVideo(const FaceModel &model)
{
	AvatarVideoOptions o;
	o.render.width = 96;
	o.render.height = 64;
	return AvatarVideo::create(model, o);
}

TEST(AvatarVideoTest, DrawsTheDefaultAvatarAtTheAskedSize)
{
	if (Result<std::unique_ptr<EglContext>> ctx = EglContext::create(); !ctx)
		GTEST_SKIP() << ctx.error().message();
	const FaceModel &model = test::syntheticModel();
	Result<std::unique_ptr<AvatarVideo>> video = smallVideo(model);
	ASSERT_TRUE(video) << video.error().message();
	EXPECT_EQ((*video)->size(), cv::Size(96, 64));
	EXPECT_FALSE((*video)->glRenderer().empty());
	const Eigen::VectorXd bs = Eigen::VectorXd::Zero(model.shape().numParams());
	cv::Mat texture;
	std::vector<float> scratch;
	model.shapeNormalisedImage(Eigen::VectorXd::Zero(model.appearance().numParams()), texture,
	                           scratch);
	cv::Mat out;
	ASSERT_TRUE((*video)->render(bs, texture, (*video)->sweepPose(0), out));
	EXPECT_EQ(out.size(), cv::Size(96, 64));
	// Something is drawn on the background.
	cv::Scalar mean, dev;
	cv::meanStdDev(out, mean, dev);
	EXPECT_GT(dev[0] + dev[1] + dev[2], 1.0);
}

// Collects the frames it is given.
class KeepingSink : public FrameSink
{
public:
	Status writeFrame(const cv::Mat &bgr) override
	{
		frames.push_back(bgr.clone());
		return {};
	}
	Status writeAudio(std::span<const int16_t>) override { return {}; }
	Status close() override { return {}; }
	std::vector<cv::Mat> frames;
};

TEST(AvatarVideoTest, RendersEveryFrameOfATrackWithItsOwnPose)
{
	if (Result<std::unique_ptr<EglContext>> ctx = EglContext::create(); !ctx)
		GTEST_SKIP() << ctx.error().message();
	const FaceModel &model = test::syntheticModel();
	Result<std::unique_ptr<AvatarVideo>> video = smallVideo(model);
	ASSERT_TRUE(video) << video.error().message();
	// Three frames: the mean face twice, then the first shape mode pushed out; the
	// tracked pose moves the face in the last two.
	ParameterTrack track;
	track.fps = 25;
	track.times = { 0.0, 0.04, 0.08 };
	track.bs = Eigen::MatrixXd::Zero(3, model.shape().numParams());
	track.ba = Eigen::MatrixXd::Zero(3, model.appearance().numParams());
	track.bs(2, 0) = 2 * std::sqrt(model.shape().variances()[0]);
	const SimilarityTransform centred = model.meanPose();
	SimilarityTransform moved = centred;
	moved.tx += 10;
	track.pose = { centred, moved, moved };
	KeepingSink tracked, swept;
	ASSERT_TRUE((*video)->renderTrack(model, track, true, tracked));
	ASSERT_TRUE((*video)->renderTrack(model, track, false, swept));
	ASSERT_EQ(tracked.frames.size(), 3u);
	ASSERT_EQ(swept.frames.size(), 3u);
	auto differ = [](const cv::Mat &a, const cv::Mat &b) {
		return cv::norm(a, b, cv::NORM_L1) > 0;
	};
	EXPECT_TRUE(differ(tracked.frames[0], tracked.frames[1])); // the pose moved
	EXPECT_TRUE(differ(tracked.frames[1], tracked.frames[2])); // the shape moved
	// No sweep without a --yaw: the first two swept frames are alike.
	EXPECT_FALSE(differ(swept.frames[0], swept.frames[1]));
	// A tracked pose needs one pose a frame.
	track.pose.pop_back();
	Status s = (*video)->renderTrack(model, track, true, tracked);
	ASSERT_FALSE(s);
	EXPECT_EQ(s.error().code(), ErrorCode::InvalidArgument);
}

TEST(AvatarVideoTest, NamesAnAvatarFileItCannotRead)
{
	AvatarVideoOptions o;
	o.avatar = "/nonexistent/head.glb";
	Result<std::unique_ptr<AvatarVideo>> video = AvatarVideo::create(test::syntheticModel(), o);
	ASSERT_FALSE(video);
	EXPECT_NE(video.error().message().find("/nonexistent/head.glb"), std::string::npos)
	        << video.error().message();
}

TEST(AvatarVideoTest, SweepPoseSwingsTheYawAndHoldsItWithoutAPeriod)
{
	// Period 0: the same fixed yaw at every time.
	const glm::mat4 a = AvatarVideo::sweepPose(0.0, 20, 0),
	                b = AvatarVideo::sweepPose(5.0, 20, 0);
	EXPECT_EQ(a, b);
	EXPECT_NE(a, glm::mat4(1.0f));
	// A sweep starts facing forward and is at its amplitude a quarter period on.
	const glm::mat4 start = AvatarVideo::sweepPose(0.0, 20, 4);
	const glm::mat4 quarter = AvatarVideo::sweepPose(1.0, 20, 4);
	EXPECT_NEAR(start[0][0], 1.0f, 1e-6f);
	for (int c = 0; c < 4; ++c)
		for (int r = 0; r < 4; ++r)
			EXPECT_NEAR(quarter[c][r], a[c][r], 1e-5f);
}

} // namespace
} // namespace th
