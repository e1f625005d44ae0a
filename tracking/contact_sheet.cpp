#include "tracking/contact_sheet.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/corpus.h"
#include "capture/corpus_layout.h"
#include "capture/source_factory.h"
#include "platform/htk_label.h"
#include "platform/landmarks_csv.h"

namespace th {

cv::Mat composeContactSheet(const std::vector<SheetTile> &tiles, int columns)
{
	if (tiles.empty() || columns < 1)
		return {};
	int tileW = 0, tileH = 0;
	for (const SheetTile &t : tiles) {
		tileW = std::max(tileW, t.image.cols);
		tileH = std::max(tileH, t.image.rows);
	}
	constexpr int kCaption = 18;
	const int rows = (static_cast<int>(tiles.size()) + columns - 1) / columns;
	cv::Mat sheet(rows * (tileH + kCaption), columns * tileW, CV_8UC3, cv::Scalar(32, 32, 32));
	for (size_t i = 0; i < tiles.size(); ++i) {
		const SheetTile &t = tiles[i];
		const int x0 = static_cast<int>(i % static_cast<size_t>(columns)) * tileW;
		const int y0 =
		        static_cast<int>(i / static_cast<size_t>(columns)) * (tileH + kCaption);
		cv::Mat cell = sheet(cv::Rect(x0, y0, t.image.cols, t.image.rows));
		t.image.copyTo(cell);
		for (size_t p = 0; p + 1 < t.xy.size(); p += 2) {
			// Sub-pixel dots (shift 4) so that a person sees where the points really
			// are.
			cv::Point c(static_cast<int>(std::lround(t.xy[p] * 16)),
			            static_cast<int>(std::lround(t.xy[p + 1] * 16)));
			cv::circle(cell, c, 16, cv::Scalar(0, 255, 0), cv::FILLED, cv::LINE_AA, 4);
		}
		cv::putText(sheet, t.caption, cv::Point(x0 + 4, y0 + tileH + 13),
		            cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(230, 230, 230), 1,
		            cv::LINE_AA);
	}
	return sheet;
}

Result<std::vector<SheetTile>> sampleCorpusTiles(const fs::path &corpusDir, int count)
{
	Result<Corpus> corpus = Corpus::open(corpusDir);
	if (!corpus)
		return corpus.error();
	const std::vector<std::string> &takes = corpus->info().takes;
	if (takes.empty())
		return Error{ ErrorCode::InvalidArgument,
			      corpusDir.string() + ": the corpus has no takes" };

	std::vector<SheetTile> tiles;
	const int perTake = std::max(1, (count + static_cast<int>(takes.size()) - 1) /
	                                        static_cast<int>(takes.size()));
	for (size_t k = 0; k < takes.size() && static_cast<int>(tiles.size()) < count; ++k) {
		const fs::path dir = corpus->takeDir(takes[k]);
		Result<TakeInfo> info = corpus->readTake(takes[k]);
		if (!info)
			return info.error();
		Result<LandmarkTable> marks = readLandmarksCsv(dir / corpus_file::kLandmarks);
		Result<std::vector<Label>> phones = readHtkLabels(dir / corpus_file::kPhones);
		Result<std::unique_ptr<FrameSource>> src =
		        openFrameSource(takeUri(corpusDir, takes[k]));
		if (!src)
			return src.error();

		// Frames spread over the take, away from its silent ends.
		std::vector<int64_t> wanted;
		const int64_t n = info->frameCount;
		for (int j = 0; j < perTake; ++j)
			wanted.push_back(n * (2 * j + 1) / (2 * perTake));

		Frame buffer;
		size_t w = 0;
		Status read = forEachFrame(**src, buffer, [&](const Frame &frame) {
			if (w >= wanted.size() || static_cast<int>(tiles.size()) >= count)
				return false;
			if (frame.index != wanted[w])
				return true;
			SheetTile tile;
			tile.image = frame.image.clone();
			if (marks && static_cast<size_t>(frame.index) < marks->rows()) {
				const double *r = marks->row(static_cast<size_t>(frame.index));
				tile.xy.assign(r, r + 2 * marks->numPoints);
			}
			std::string phone = "?";
			const double t = static_cast<double>(frame.index) / corpus->info().fps;
			if (phones)
				for (const Label &l : *phones)
					if (t >= l.startSeconds() && t < l.endSeconds())
						phone = l.name;
			tile.caption =
			        takes[k] + " #" + std::to_string(frame.index) + " /" + phone + "/";
			tiles.push_back(std::move(tile));
			++w;
			return true;
		});
		if (!read)
			return read.error();
	}
	return tiles;
}

Result<std::vector<SheetTile>> sampleTrackedTiles(const std::string &uri,
                                                  const LandmarkTable &marks, int count)
{
	Result<std::unique_ptr<FrameSource>> src = openFrameSource(uri);
	if (!src)
		return src.error();
	const size_t rows = marks.rows();
	const size_t wanted = static_cast<size_t>(std::max(0, count));
	const size_t step = std::max<size_t>(1, rows / std::max<size_t>(1, wanted));
	std::vector<SheetTile> tiles;
	size_t r = 0;
	Frame buffer;
	Status read = forEachFrame(**src, buffer, [&](const Frame &frame) {
		// The table's rows are the source's frames in order, from its start.
		if (r >= rows || tiles.size() >= wanted)
			return false;
		if (r % step == 0) {
			SheetTile t;
			t.image = frame.image.clone();
			t.xy.assign(marks.row(r), marks.row(r) + 2 * marks.numPoints);
			char caption[64];
			std::snprintf(caption, sizeof(caption), "frame %lld  conf %.2f",
			              static_cast<long long>(marks.frame[r]),
			              marks.confidence.empty() ? 1.0 : marks.confidence[r]);
			t.caption = caption;
			tiles.push_back(std::move(t));
		}
		++r;
		return true;
	});
	if (!read)
		return read.error();
	return tiles;
}

Status writePng(const fs::path &path, const cv::Mat &image)
{
	std::vector<uint8_t> png;
	if (image.empty() || !cv::imencode(".png", image, png))
		return Error{ ErrorCode::Io, path.string() + ": cannot encode PNG" };
	return writeFileAtomic(
	        path, std::string_view(reinterpret_cast<const char *>(png.data()), png.size()));
}

} // namespace th
