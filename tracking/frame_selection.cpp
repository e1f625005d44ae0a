#include "tracking/frame_selection.h"

#include <algorithm>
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

} // namespace th
