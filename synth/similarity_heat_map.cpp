#include "synth/similarity_heat_map.h"

#include <algorithm>
#include <cstdio>
#include <string>

#include <opencv2/imgproc.hpp>

namespace th {

std::vector<Phone> phonesByClass()
{
	std::vector<Phone> order(allPhones().begin(), allPhones().end());
	std::stable_sort(order.begin(), order.end(), [](Phone a, Phone b) {
		return static_cast<int>(phoneClass(a)) < static_cast<int>(phoneClass(b));
	});
	return order;
}

cv::Mat similarityHeatMap(const SimilarityMatrix &s)
{
	const std::vector<Phone> order = phonesByClass();
	const int n = static_cast<int>(order.size());
	constexpr int cell = 20, margin = 34, barWidth = 16, barGap = 12, legend = 44;
	const int side = margin + n * cell;
	cv::Mat values(n, n, CV_8UC1);
	for (int r = 0; r < n; ++r)
		for (int c = 0; c < n; ++c)
			values.at<uint8_t>(r, c) = cv::saturate_cast<uint8_t>(
			        255.0 *
			        s.S(order[static_cast<size_t>(r)], order[static_cast<size_t>(c)]));
	cv::Mat colours;
	cv::applyColorMap(values, colours, cv::COLORMAP_VIRIDIS);
	cv::Mat img(side + 8, side + barGap + barWidth + legend, CV_8UC3,
	            cv::Scalar(255, 255, 255));
	const cv::Scalar grey(150, 150, 150), black(0, 0, 0);
	for (int r = 0; r < n; ++r)
		for (int c = 0; c < n; ++c) {
			const bool seen = s.observed(order[static_cast<size_t>(r)]) &&
			                  s.observed(order[static_cast<size_t>(c)]);
			const cv::Vec3b v = colours.at<cv::Vec3b>(r, c);
			cv::rectangle(
			        img,
			        cv::Rect(margin + c * cell, margin + r * cell, cell - 1, cell - 1),
			        seen ? cv::Scalar(v[0], v[1], v[2]) : grey, cv::FILLED);
		}
	const int font = cv::FONT_HERSHEY_SIMPLEX;
	const double scale = 0.33;
	for (int i = 0; i < n; ++i) {
		const std::string name(phoneName(order[static_cast<size_t>(i)]));
		int base = 0;
		const cv::Size ts = cv::getTextSize(name, font, scale, 1, &base);
		// Row names right-aligned left of the rows; column names centred above.
		cv::putText(img, name,
		            { margin - 3 - ts.width, margin + i * cell + cell / 2 + ts.height / 2 },
		            font, scale, black, 1, cv::LINE_AA);
		cv::putText(img, name, { margin + i * cell + (cell - ts.width) / 2, margin - 5 },
		            font, scale, black, 1, cv::LINE_AA);
	}
	// Colour bar: S from 1 (top) to 0 (bottom).
	const int bx = side + barGap;
	const int bh = n * cell;
	for (int y = 0; y < bh; ++y) {
		cv::Mat one(1, 1, CV_8UC1,
		            cv::Scalar(255.0 * (1.0 - y / static_cast<double>(bh - 1))));
		cv::Mat c;
		cv::applyColorMap(one, c, cv::COLORMAP_VIRIDIS);
		const cv::Vec3b v = c.at<cv::Vec3b>(0, 0);
		cv::line(img, { bx, margin + y }, { bx + barWidth - 1, margin + y },
		         cv::Scalar(v[0], v[1], v[2]));
	}
	for (double t : { 0.0, 0.5, 1.0 }) {
		char buf[8];
		std::snprintf(buf, sizeof(buf), "%.1f", t);
		const int y = margin + static_cast<int>((1 - t) * (bh - 1));
		cv::putText(img, buf, { bx + barWidth + 4, y + 4 }, font, scale, black, 1,
		            cv::LINE_AA);
	}
	return img;
}

} // namespace th
