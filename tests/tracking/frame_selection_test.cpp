#include <algorithm>
#include <set>

#include <gtest/gtest.h>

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

} // namespace
} // namespace th
