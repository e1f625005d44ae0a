// talkinghead label: pick the frames to hand-label and propose their landmarks.

#include <cstdio>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "app/cli.h"
#include "capture/source_factory.h"
#include "platform/pts.h"
#include "tracking/contact_sheet.h"
#include "tracking/face_detector.h"
#include "tracking/frame_selection.h"
#include "tracking/landmark_predictor.h"

namespace th::cli {

namespace {

struct LabelArgs {
	std::string video;
	std::string out;
	int count = 30;
	bool proposals = true;
};

std::string stemFor(int64_t index)
{
	char s[32];
	std::snprintf(s, sizeof(s), "frame_%06lld", static_cast<long long>(index));
	return s;
}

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

	Status s = createDirectories(args.out);
	if (!s)
		return fail(s.error());

	std::unique_ptr<DlibFaceDetector> detector;
	std::unique_ptr<LandmarkPredictor> predictor;
	if (args.proposals) {
		Result<std::unique_ptr<LandmarkPredictor>> p = LandmarkPredictor::load();
		if (!p)
			return fail(p.error());
		predictor = std::move(*p);
		detector = DlibFaceDetector::create(1);
	}

	// Pass 2: write the chosen frames and their proposals.
	src = openFrameSource(args.video);
	if (!src)
		return fail(src.error());
	std::vector<SheetTile> tiles;
	size_t next = 0;
	int proposed = 0;
	while (next < chosen.size()) {
		Result<bool> got = (*src)->read(frame);
		if (!got)
			return fail(got.error());
		if (!*got)
			break;
		if (frame.index != chosen[next])
			continue;
		++next;
		const std::string stem = stemFor(frame.index);
		std::vector<uint8_t> png;
		cv::imencode(".png", frame.image, png);
		s = writeFileAtomic(
		        fs::path(args.out) / (stem + ".png"),
		        std::string_view(reinterpret_cast<const char *>(png.data()), png.size()));
		if (!s)
			return fail(s.error());
		SheetTile tile{ frame.image.clone(), {}, stem };
		if (predictor) {
			std::vector<FaceBox> boxes = detector->detect(frame.image);
			if (boxes.empty()) {
				tile.caption += " (no face found)";
			} else {
				const ShapeVector shape =
				        predictor->predict(frame.image, boxes.front());
				s = writePts(
				        fs::path(args.out) / (stem + ".pts"),
				        std::span(shape.data(), static_cast<size_t>(shape.size())));
				if (!s)
					return fail(s.error());
				tile.xy.assign(shape.data(), shape.data() + shape.size());
				++proposed;
			}
		}
		tiles.push_back(std::move(tile));
	}
	const fs::path sheet = fs::path(args.out) / "contact_sheet.png";
	s = writePng(sheet, composeContactSheet(tiles, 6));
	if (!s)
		return fail(s.error());
	std::printf(
	        "%zu of %d frames (a face found in %d) chosen to cover the face's appearance; "
	        "%d with proposed landmarks (dlib, iBUG 68, to be reviewed); contact sheet %s\n",
	        tiles.size(), selector.frames(), selector.facesFound(), proposed, sheet.c_str());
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
	        "any annotation tool are then used by `talkinghead train` as they are.");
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
