// talkinghead label: pick the frames to hand-label and propose their landmarks.

#include <cstdio>
#include <set>
#include <vector>

#include "app/cli.h"
#include "capture/source_factory.h"
#include "tracking/contact_sheet.h"
#include "tracking/face_detector.h"
#include "tracking/frame_selection.h"
#include "tracking/labelling_folder.h"
#include "tracking/landmark_predictor.h"

namespace th::cli {

namespace {

struct LabelArgs {
	std::string video;
	std::string out;
	int count = 30;
	bool proposals = true;
};

int runLabel(const LabelArgs &args)
{
	// Pass 1: a small appearance descriptor of every frame's face (the video is
	// not kept in memory: 5,000 frames of 360x288 would be 1.5 GB).
	Result<std::unique_ptr<FrameSource>> src = openFrameSource(args.video);
	if (!src)
		return fail(src.error());
	std::unique_ptr<DlibFaceDetector> finder = DlibFaceDetector::create(0);
	CoveringFrameSelector selector(finder.get());
	Frame frame;
	for (;;) {
		Result<bool> got = (*src)->read(frame);
		if (!got)
			return fail(got.error());
		if (!*got)
			break;
		selector.add(frame.image);
	}
	if (selector.frames() == 0)
		return fail(args.video + ": no frames");
	const std::vector<int> chosen = selector.select(args.count);
	if (selector.facesFound() < args.count)
		std::fprintf(stderr,
		             "label: a face was found in only %d of %d frames: choosing among "
		             "whole frames\n",
		             selector.facesFound(), selector.frames());

	Result<std::unique_ptr<LabellingFolder>> folder = LabellingFolder::open(args.out);
	if (!folder)
		return fail(folder.error());

	std::unique_ptr<DlibFaceDetector> detector;
	std::unique_ptr<LandmarkPredictor> predictor;
	if (args.proposals) {
		Result<std::unique_ptr<LandmarkPredictor>> p = LandmarkPredictor::load();
		if (!p)
			return fail(p.error());
		predictor = std::move(*p);
		detector = DlibFaceDetector::create(1);
	}

	// Pass 2: the chosen frames and their proposals, and the frames an earlier
	// run left in the folder (to tell its untouched proposals from corrected ones).
	src = openFrameSource(args.video);
	if (!src)
		return fail(src.error());
	const std::set<int> wanted(chosen.begin(), chosen.end());
	std::vector<SheetTile> tiles;
	int proposed = 0;
	for (;;) {
		Result<bool> got = (*src)->read(frame);
		if (!got)
			return fail(got.error());
		if (!*got)
			break;
		const bool isChosen = wanted.count(static_cast<int>(frame.index)) != 0;
		if (!isChosen && !(*folder)->hasEarlier(frame.index))
			continue;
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
		if (!label)
			return fail(label.error());
		if (!isChosen)
			continue;
		const bool kept = !std::equal(label->begin(), label->end(), shape.data(),
		                              shape.data() + shape.size());
		SheetTile tile{ frame.image.clone(), std::move(*label),
			        labelFrameStem(frame.index) };
		if (kept)
			tile.caption += " (your label, kept)";
		else if (predictor && !faceFound)
			tile.caption += " (no face found)";
		else if (faceFound)
			++proposed;
		tiles.push_back(std::move(tile));
	}
	if (Status c = (*folder)->commit(composeContactSheet(tiles, 6)); !c)
		return fail(c.error());
	const LabellingFolder &f = **folder;
	for (const std::string &name : f.kept())
		std::fprintf(stderr, "label: kept %s: %s\n", name.c_str(),
		             args.proposals ? "it is not dlib's proposal (corrected?)"
		                            : "an earlier label, never replaced without proposals");
	for (const std::string &name : f.unvisited())
		std::fprintf(stderr,
		             "label: left %s of an earlier run: the video has no such frame\n",
		             name.c_str());
	for (const std::string &name : f.notRemoved())
		std::fprintf(stderr, "label: could not remove %s of an earlier run\n",
		             name.c_str());
	std::printf(
	        "%zu of %d frames (a face found in %d) chosen to cover the face's appearance; "
	        "%d with proposed landmarks (dlib, iBUG 68, to be reviewed), %zu earlier labels "
	        "kept, %d files of an earlier run removed; contact sheet %s\n",
	        tiles.size(), selector.frames(), selector.facesFound(), proposed, f.kept().size(),
	        f.removed(), (f.dir() / "contact_sheet.png").c_str());
	return kExitOk;
}

} // namespace

void addLabelCommand(CLI::App &app, int &exitCode)
{
	auto args = std::make_shared<LabelArgs>();
	CLI::App *cmd = addCommand(
	        app, "label", "Pick the frames to label by hand, with dlib's proposals",
	        "Pick the frames to label by hand: N frames that cover the appearance range of "
	        "the\n"
	        "video (farthest-point sampling of a small appearance descriptor, not N "
	        "consecutive\n"
	        "frames), written as PNG with dlib's 68-point proposals as iBUG .pts files beside\n"
	        "them and a contact sheet (contact_sheet.png) for review. Corrected .pts files "
	        "from\n"
	        "any annotation tool are then used by `talkinghead train` as they are.\n"
	        "A rerun into the same folder keeps every .pts that is not exactly dlib's "
	        "proposal\n"
	        "(a corrected one), with its frame, and removes the untouched proposals of "
	        "frames\n"
	        "no longer chosen; a folder of another video's frames is refused.");
	cmd->add_option("--video", args->video, "Source: a file: or take: URI, or a path")
	        ->required();
	cmd->add_option("--count", args->count, "Frames to pick")
	        ->capture_default_str()
	        ->check(CLI::Range(3, 1000));
	cmd->add_option("--out", args->out, "Folder for the frames and proposals")->required();
	cmd->add_flag("!--no-proposals", args->proposals, "Write the frames only, no landmarks");
	cmd->callback([args, &exitCode] { exitCode = runLabel(*args); });
}

} // namespace th::cli
