#include "tracking/image_pyramid.h"

namespace th {

void pyramidDown(const cv::Mat &src, cv::Mat &dst, cv::Mat &rows)
{
	const int w = src.cols, h = src.rows;
	const int dw = (w + 1) / 2, dh = (h + 1) / 2;
	rows.create(h, dw, CV_32F);
	dst.create(dh, dw, CV_32F);
	auto reflect = [](int i, int n) {
		if (n == 1)
			return 0;
		while (i < 0 || i >= n)
			i = i < 0 ? -i : 2 * n - 2 - i;
		return i;
	};
	for (int y = 0; y < h; ++y) {
		const float *s = src.ptr<float>(y);
		float *r = rows.ptr<float>(y);
		for (int x = 0; x < dw; ++x) {
			const int c = 2 * x;
			if (c >= 2 && c + 2 < w)
				r[x] = (s[c - 2] + s[c + 2] + 4 * (s[c - 1] + s[c + 1]) +
				        6 * s[c]) /
				       16;
			else
				r[x] = (s[reflect(c - 2, w)] + s[reflect(c + 2, w)] +
				        4 * (s[reflect(c - 1, w)] + s[reflect(c + 1, w)]) +
				        6 * s[c]) /
				       16;
		}
	}
	for (int y = 0; y < dh; ++y) {
		const int c = 2 * y;
		const float *a = rows.ptr<float>(reflect(c - 2, h));
		const float *b = rows.ptr<float>(reflect(c - 1, h));
		const float *m = rows.ptr<float>(c);
		const float *d = rows.ptr<float>(reflect(c + 1, h));
		const float *e = rows.ptr<float>(reflect(c + 2, h));
		float *o = dst.ptr<float>(y);
		for (int x = 0; x < dw; ++x)
			o[x] = (a[x] + e[x] + 4 * (b[x] + d[x]) + 6 * m[x]) / 16;
	}
}

} // namespace th
