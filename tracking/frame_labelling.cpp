#include "tracking/frame_labelling.h"

#include <algorithm>
#include <optional>
#include <set>

#include "capture/source_factory.h"
#include "tracking/contact_sheet.h"
#include "tracking/face_detector.h"
#include "tracking/frame_selection.h"
#include "tracking/labelling_folder.h"
#include "tracking/landmark_predictor.h"

namespace th {

Result<LabellingReport> labelVideo(const std::string &videoUri, const fs::path &out,
                                   const LabellingOptions &options)
{
	// Pass 1: a small appearance descriptor of every frame's face.
	Result<std::unique_ptr<FrameSource>> src = openFrameSource(videoUri);
	if (!src)
		return src.error();
	std::unique_ptr<DlibFaceDetector> finder = DlibFaceDetector::create(0);
	CoveringFrameSelector selector(finder.get());
	// The selector numbers frames in the order added; a video with frames that
	// do not decode has gaps in its frame numbers, so keep each one's number.
	std::vector<int64_t> frameIndex;
	Frame buffer;
	Status read = forEachFrame(**src, buffer, [&](const Frame &frame) {
		selector.add(frame.image);
		frameIndex.push_back(frame.index);
		return true;
	});
	if (!read)
		return read.error();
	if (selector.frames() == 0)
		return Error{ ErrorCode::InvalidArgument, videoUri + ": no frames" };
	const std::vector<int> chosen = selector.select(options.count);
	LabellingReport report;
	report.frames = selector.frames();
	report.facesFound = selector.facesFound();

	Result<std::unique_ptr<LabellingFolder>> folder = LabellingFolder::open(out);
	if (!folder)
		return folder.error();
	std::unique_ptr<DlibFaceDetector> detector;
	std::unique_ptr<LandmarkPredictor> predictor;
	if (options.proposals) {
		Result<std::unique_ptr<LandmarkPredictor>> p = LandmarkPredictor::load();
		if (!p)
			return p.error();
		predictor = std::move(*p);
		detector = DlibFaceDetector::create(1);
	}

	// Pass 2: the chosen frames and their proposals, and the frames an earlier
	// run left in the folder (to tell its untouched proposals from corrected ones).
	src = openFrameSource(videoUri);
	if (!src)
		return src.error();
	std::set<int64_t> wanted;
	for (int i : chosen)
		wanted.insert(frameIndex[static_cast<size_t>(i)]);
	std::vector<SheetTile> tiles;
	std::optional<Error> fault;
	read = forEachFrame(**src, buffer, [&](const Frame &frame) {
		const bool isChosen = wanted.count(frame.index) != 0;
		if (!isChosen && !(*folder)->hasEarlier(frame.index))
			return true;
		ShapeVector shape;
		bool faceFound = false;
		if (predictor) {
			std::vector<FaceBox> boxes = detector->detect(frame.image);
			if (!boxes.empty()) {
				shape = predictor->predict(frame.image, boxes.front());
				faceFound = true;
			}
		}
		Result<std::vector<double>> label = (*folder)->addFrame(
		        frame.index, frame.image, isChosen, predictor != nullptr,
		        std::span(shape.data(), static_cast<size_t>(shape.size())));
		if (!label) {
			fault = label.error();
			return false;
		}
		if (!isChosen)
			return true;
		const bool kept = !std::equal(label->begin(), label->end(), shape.data(),
		                              shape.data() + shape.size());
		SheetTile tile{ frame.image.clone(), std::move(*label),
			        labelFrameStem(frame.index) };
		if (kept)
			tile.caption += " (your label, kept)";
		else if (predictor && !faceFound)
			tile.caption += " (no face found)";
		else if (faceFound)
			++report.proposed;
		tiles.push_back(std::move(tile));
		return true;
	});
	if (!read)
		return read.error();
	if (fault)
		return *fault;
	if (Status c = (*folder)->commit(composeContactSheet(tiles, 6)); !c)
		return c.error();
	const LabellingFolder &f = **folder;
	report.chosen = static_cast<int>(tiles.size());
	report.kept = f.kept();
	report.unvisited = f.unvisited();
	report.notRemoved = f.notRemoved();
	report.removed = f.removed();
	report.contactSheet = f.dir() / "contact_sheet.png";
	return report;
}

} // namespace th
