#include <algorithm>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "synthetic_face.h"
#include "tracking/frame_selection.h"

namespace th {
namespace {

// Frames along a line: feature row i is i times a fixed direction.
Eigen::MatrixXf line(int n)
{
	Eigen::MatrixXf f(n, 5);
	for (int i = 0; i < n; ++i)
		f.row(i) << i, 2.0f * i, 0, -static_cast<float>(i), 0.5f * i;
	return f;
}

TEST(FrameSelection, PicksTheExtremesOfALine)
{
	// From the middle frame, the farthest are the two ends.
	EXPECT_EQ(selectCoveringFrames(line(11), 3), (std::vector<int>{ 0, 5, 10 }));
	const std::vector<int> two = selectCoveringFrames(line(11), 2);
	ASSERT_EQ(two.size(), 2u);
	EXPECT_TRUE(two == (std::vector<int>{ 0, 5 }) || two == (std::vector<int>{ 5, 10 }));
	// Five frames of 21 split the line into quarters.
	EXPECT_EQ(selectCoveringFrames(line(21), 5), (std::vector<int>{ 0, 5, 10, 15, 20 }));
}

TEST(FrameSelection, SortedWithoutDuplicates)
{
	// Three distinct frames, each repeated: asking for more than three must still
	// give distinct indices.
	Eigen::MatrixXf f(9, 2);
	for (int i = 0; i < 9; ++i)
		f.row(i) << static_cast<float>(i % 3), static_cast<float>((i % 3) * (i % 3));
	for (int count = 1; count <= 8; ++count) {
		const std::vector<int> s = selectCoveringFrames(f, count);
		ASSERT_EQ(s.size(), static_cast<size_t>(count));
		EXPECT_TRUE(std::is_sorted(s.begin(), s.end()));
		EXPECT_EQ(std::set<int>(s.begin(), s.end()).size(), s.size()) << "count " << count;
		if (count >= 3) {
			// The first three cover all three distinct frames.
			std::set<int> kinds;
			for (int i : s)
				kinds.insert(i % 3);
			EXPECT_EQ(kinds.size(), 3u) << "count " << count;
		}
	}
}

TEST(FrameSelection, EdgeCounts)
{
	EXPECT_TRUE(selectCoveringFrames(line(4), 0).empty());
	EXPECT_TRUE(selectCoveringFrames(Eigen::MatrixXf(0, 3), 2).empty());
	EXPECT_EQ(selectCoveringFrames(line(4), 4), (std::vector<int>{ 0, 1, 2, 3 }));
	EXPECT_EQ(selectCoveringFrames(line(4), 9), (std::vector<int>{ 0, 1, 2, 3 }));
}

TEST(FrameSelection, DescriptorIsNormalisedAndLightingInsensitive)
{
	const cv::Mat face = test::renderFace({});
	const Eigen::VectorXf d = frameDescriptor(face);
	ASSERT_EQ(d.size(), 32 * 24);
	EXPECT_NEAR(d.mean(), 0, 1e-6);
	EXPECT_NEAR(d.norm(), 1, 1e-5);
	cv::Mat dimmer;
	face.convertTo(dimmer, -1, 0.6, 15);
	// (Up to the rounding of the dimmer 8-bit image.)
	EXPECT_LT((frameDescriptor(dimmer) - d).norm(), 0.05);
	test::FaceParams moved;
	moved.cx += 20;
	EXPECT_GT((frameDescriptor(test::renderFace(moved)) - d).norm(), 0.2);
	const Eigen::VectorXf small = frameDescriptor(face, 8, 6);
	EXPECT_EQ(small.size(), 48);
	// A constant frame has no structure: all zeros, not NaN.
	const Eigen::VectorXf flat = frameDescriptor(cv::Mat(50, 60, CV_8UC3, cv::Scalar::all(9)));
	EXPECT_TRUE(flat.allFinite());
	EXPECT_EQ(flat.norm(), 0);
}

// A detector that always reports the same box, or none.
class FixedBoxDetector : public FaceDetector
{
public:
	explicit FixedBoxDetector(std::vector<FaceBox> boxes) : boxes_(std::move(boxes)) {}
	std::vector<FaceBox> detect(const cv::Mat &) override { return boxes_; }

private:
	std::vector<FaceBox> boxes_;
};

// Frames whose picture is dominated by a big change outside the face (a bright
// block sweeping over the left half, like a hand or the lamp), while the "face"
// at the right holds one of four mouth shapes that repeat.
std::vector<cv::Mat> distractedFrames()
{
	std::vector<cv::Mat> frames;
	for (int i = 0; i < 40; ++i) {
		cv::Mat f(120, 160, CV_8UC3, cv::Scalar(90, 90, 90));
		cv::rectangle(f, cv::Rect(0, 0, 2 * i, 120), cv::Scalar(250, 250, 250), cv::FILLED);
		cv::rectangle(f, cv::Rect(100, 20, 50, 70), cv::Scalar(150, 160, 170), cv::FILLED);
		const int open = 2 + 6 * (i % 4); // the mouth: 2, 8, 14 or 20 pixels tall
		cv::rectangle(f, cv::Rect(112, 68 - open / 2, 26, open), cv::Scalar(40, 30, 30),
		              cv::FILLED);
		frames.push_back(f);
	}
	return frames;
}

std::set<int> mouthStates(const std::vector<int> &chosen)
{
	std::set<int> states;
	for (int i : chosen)
		states.insert(i % 4);
	return states;
}

TEST(CoveringFrameSelector, CoversTheFaceNotTheBackground)
{
	const std::vector<cv::Mat> frames = distractedFrames();
	FixedBoxDetector detector({ FaceBox{ 100, 20, 50, 70, 1 } });
	CoveringFrameSelector withFaces(&detector);
	CoveringFrameSelector wholeFrames(nullptr);
	for (const cv::Mat &f : frames) {
		withFaces.add(f);
		wholeFrames.add(f);
	}
	EXPECT_EQ(withFaces.facesFound(), 40);
	EXPECT_EQ(wholeFrames.facesFound(), 0);
	// Four frames from the face region are the four mouth shapes.
	EXPECT_EQ(mouthStates(withFaces.select(4)), (std::set<int>{ 0, 1, 2, 3 }));
	// The whole frames follow the sweeping block and miss at least one shape.
	EXPECT_LT(mouthStates(wholeFrames.select(4)).size(), 4u);
}

TEST(CoveringFrameSelector, FallsBackToWholeFramesWithoutEnoughFaces)
{
	const std::vector<cv::Mat> frames = distractedFrames();
	FixedBoxDetector none({});
	CoveringFrameSelector selector(&none);
	for (const cv::Mat &f : frames)
		selector.add(f);
	EXPECT_EQ(selector.frames(), 40);
	EXPECT_EQ(selector.facesFound(), 0);
	const std::vector<int> chosen = selector.select(5);
	ASSERT_EQ(chosen.size(), 5u);
	EXPECT_TRUE(std::is_sorted(chosen.begin(), chosen.end()));
	// A box entirely outside the picture counts as no face.
	FixedBoxDetector outside({ FaceBox{ 500, 500, 40, 40, 1 } });
	CoveringFrameSelector off(&outside);
	off.add(frames.front());
	EXPECT_EQ(off.facesFound(), 0);
	EXPECT_TRUE(CoveringFrameSelector(nullptr).select(3).empty());
}

} // namespace
} // namespace th
