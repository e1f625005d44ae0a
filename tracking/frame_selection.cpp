#include "tracking/frame_selection.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/SVD>
#include <opencv2/imgproc.hpp>

namespace th {

Eigen::VectorXf frameDescriptor(const cv::Mat &bgr, int width, int height)
{
	cv::Mat grey, small, f;
	if (bgr.channels() == 3)
		cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
	else
		grey = bgr;
	cv::resize(grey, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
	small.convertTo(f, CV_32F);
	Eigen::VectorXf v(width * height);
	for (int y = 0; y < height; ++y)
		for (int x = 0; x < width; ++x)
			v[y * width + x] = f.at<float>(y, x);
	v.array() -= v.mean();
	const float n = v.norm();
	if (n > 0)
		v /= n;
	return v;
}

std::vector<int> selectCoveringFrames(const Eigen::MatrixXf &features, int count, int components)
{
	const Eigen::Index n = features.rows();
	if (n == 0 || count <= 0)
		return {};
	if (count >= n) {
		std::vector<int> all(static_cast<size_t>(n));
		for (Eigen::Index i = 0; i < n; ++i)
			all[static_cast<size_t>(i)] = static_cast<int>(i);
		return all;
	}
	const Eigen::RowVectorXf mean = features.colwise().mean();
	const Eigen::MatrixXf centred = features.rowwise() - mean;
	// Leading directions from the SVD of the (frames x dims) matrix.
	Eigen::BDCSVD<Eigen::MatrixXf> svd(centred, Eigen::ComputeThinV);
	const Eigen::Index k = std::min<Eigen::Index>(components, svd.matrixV().cols());
	const Eigen::MatrixXf z = centred * svd.matrixV().leftCols(k);

	Eigen::Index first = 0;
	z.rowwise().squaredNorm().minCoeff(&first);
	std::vector<int> chosen{ static_cast<int>(first) };
	Eigen::VectorXf dist = (z.rowwise() - z.row(first)).rowwise().squaredNorm();
	// A chosen frame is marked below any distance (and the minimum keeps it there),
	// so that once only repeats of chosen frames remain, all at distance 0, the
	// next pick is one of them and never a chosen frame again.
	dist[first] = -1;
	while (static_cast<int>(chosen.size()) < count) {
		Eigen::Index next = 0;
		dist.maxCoeff(&next);
		chosen.push_back(static_cast<int>(next));
		dist = dist.cwiseMin((z.rowwise() - z.row(next)).rowwise().squaredNorm());
		dist[next] = -1;
	}
	std::sort(chosen.begin(), chosen.end());
	return chosen;
}

namespace {

Eigen::MatrixXf stack(const std::vector<Eigen::VectorXf> &rows)
{
	Eigen::MatrixXf m(static_cast<Eigen::Index>(rows.size()), rows.front().size());
	for (size_t i = 0; i < rows.size(); ++i)
		m.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
	return m;
}

} // namespace

void CoveringFrameSelector::add(const cv::Mat &bgr)
{
	const int index = static_cast<int>(whole_.size());
	whole_.push_back(frameDescriptor(bgr));
	if (!detector_)
		return;
	const std::vector<FaceBox> boxes = detector_->detect(bgr);
	if (boxes.empty())
		return;
	const FaceBox &b = boxes.front();
	const double grow = 0.1 * b.width;
	const cv::Rect box(static_cast<int>(std::lround(b.x - grow)),
	                   static_cast<int>(std::lround(b.y - grow)),
	                   static_cast<int>(std::lround(b.width + 2 * grow)),
	                   static_cast<int>(std::lround(b.height + 2 * grow)));
	const cv::Rect inside = box & cv::Rect(0, 0, bgr.cols, bgr.rows);
	if (inside.width < 8 || inside.height < 8)
		return;
	// The face, and the mouth region on its own at equal weight: the paper picks
	// its frames to cover "a broad range of the mouth shapes" (Section 3), which
	// the whole face box underweights beside hair, hands and lighting.
	const cv::Rect mouth(static_cast<int>(std::lround(b.x + 0.2 * b.width)),
	                     static_cast<int>(std::lround(b.y + 0.55 * b.height)),
	                     static_cast<int>(std::lround(0.6 * b.width)),
	                     static_cast<int>(std::lround(0.5 * b.height)));
	const cv::Rect mouthInside = mouth & cv::Rect(0, 0, bgr.cols, bgr.rows);
	if (mouthInside.width < 8 || mouthInside.height < 8)
		return;
	const Eigen::VectorXf f = frameDescriptor(bgr(inside), 24, 24);
	const Eigen::VectorXf m = frameDescriptor(bgr(mouthInside), 16, 12);
	Eigen::VectorXf both(f.size() + m.size());
	both << f, m;
	face_.push_back(both);
	faceFrames_.push_back(index);
}

std::vector<int> CoveringFrameSelector::select(int count) const
{
	if (whole_.empty())
		return {};
	if (static_cast<int>(faceFrames_.size()) < count)
		return selectCoveringFrames(stack(whole_), count);
	std::vector<int> chosen;
	for (int i : selectCoveringFrames(stack(face_), count))
		chosen.push_back(faceFrames_[static_cast<size_t>(i)]);
	return chosen; // ascending: faceFrames_ is
}

} // namespace th
