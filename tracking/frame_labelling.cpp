#include "tracking/frame_labelling.h"

#include <algorithm>
#include <optional>
#include <set>

#include "capture/source_factory.h"
#include "platform/landmarks_csv.h"
#include "tracking/contact_sheet.h"
#include "tracking/face_detector.h"
#include "tracking/frame_selection.h"
#include "tracking/labelling_folder.h"
#include "tracking/landmark_predictor.h"

namespace th {

Result<std::vector<int64_t>> weakestFrames(const LandmarkTable &track, int count, int spacing)
{
	if (track.confidence.size() != track.rows())
		return Error{ ErrorCode::InvalidArgument,
			      "the track has no confidence column to find the weakest frames by" };
	std::vector<size_t> order(track.rows());
	for (size_t i = 0; i < order.size(); ++i)
		order[i] = i;
	std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
		return track.confidence[a] < track.confidence[b];
	});
	std::vector<int64_t> out;
	for (size_t r : order) {
		if (static_cast<int>(out.size()) >= count)
			break;
		const int64_t f = track.frame[r];
		const bool near = std::any_of(out.begin(), out.end(), [&](int64_t g) {
			return std::llabs(f - g) < static_cast<long long>(spacing);
		});
		if (!near)
			out.push_back(f);
	}
	return out;
}

Result<LabellingReport> labelVideo(const std::string &videoUri, const fs::path &out,
                                   const LabellingOptions &options)
{
	LabellingReport report;
	std::set<int64_t> wanted;
	Frame buffer;
	if (!options.fromTrack.empty()) {
		// The frames the model explains worst, from the tracker's confidence.
		Result<LandmarkTable> track = readLandmarksCsv(options.fromTrack);
		if (!track)
			return track.error();
		Result<std::vector<int64_t>> weakest =
		        weakestFrames(*track, options.count, options.trackSpacing);
		if (!weakest)
			return weakest.error().withContext(options.fromTrack.string());
		wanted.insert(weakest->begin(), weakest->end());
		report.frames = static_cast<int>(track->rows());
		report.facesFound = report.frames;
	} else {
		// Pass 1: a small appearance descriptor of every frame's face.
		Result<std::unique_ptr<FrameSource>> src = openFrameSource(videoUri);
		if (!src)
			return src.error();
		std::unique_ptr<DlibFaceDetector> finder = DlibFaceDetector::create(0);
		CoveringFrameSelector selector(finder.get());
		// The selector numbers frames in the order added; a video with frames
		// that do not decode has gaps in its frame numbers, so keep each one's.
		std::vector<int64_t> frameIndex;
		Status read = forEachFrame(**src, buffer, [&](const Frame &frame) {
			selector.add(frame.image);
			frameIndex.push_back(frame.index);
			return true;
		});
		if (!read)
			return read.error();
		if (selector.frames() == 0)
			return Error{ ErrorCode::InvalidArgument, videoUri + ": no frames" };
		for (int i : selector.select(options.count))
			wanted.insert(frameIndex[static_cast<size_t>(i)]);
		report.frames = selector.frames();
		report.facesFound = selector.facesFound();
	}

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
	Result<std::unique_ptr<FrameSource>> src = openFrameSource(videoUri);
	if (!src)
		return src.error();
	std::vector<SheetTile> tiles;
	std::optional<Error> fault;
	Status read = forEachFrame(**src, buffer, [&](const Frame &frame) {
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
	if (tiles.size() < wanted.size())
		return Error{ ErrorCode::InvalidArgument,
			      videoUri + ": " + std::to_string(wanted.size() - tiles.size()) +
			              " of the frames chosen are not in the video (is " +
			              options.fromTrack.string() +
			              " the track of another video?)" };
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
