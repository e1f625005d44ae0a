// talkinghead label: pick the frames to hand-label and propose their landmarks.

#include <cstdio>

#include "app/cli.h"
#include "tracking/frame_labelling.h"

namespace th::cli {

namespace {

struct LabelArgs {
	std::string video;
	std::string out;
	std::string fromTrack;
	int count = 30;
	int spacing = LabellingOptions{}.trackSpacing;
	bool proposals = true;
};

int runLabel(const LabelArgs &args)
{
	LabellingOptions options;
	options.count = args.count;
	options.proposals = args.proposals;
	options.fromTrack = args.fromTrack;
	options.trackSpacing = args.spacing;
	Result<LabellingReport> r = labelVideo(args.video, args.out, options);
	if (!r)
		return fail(r.error());
	if (args.fromTrack.empty() && r->facesFound < args.count)
		std::fprintf(stderr,
		             "label: a face was found in only %d of %d frames: chose among whole "
		             "frames\n",
		             r->facesFound, r->frames);
	for (const std::string &name : r->kept)
		std::fprintf(stderr, "label: kept %s: %s\n", name.c_str(),
		             args.proposals ? "it is not dlib's proposal (corrected?)"
		                            : "an earlier label, never replaced without proposals");
	for (const std::string &name : r->unvisited)
		std::fprintf(stderr,
		             "label: left %s of an earlier run: the video has no such frame\n",
		             name.c_str());
	for (const std::string &name : r->notRemoved)
		std::fprintf(stderr, "label: could not remove %s of an earlier run\n",
		             name.c_str());
	if (args.fromTrack.empty())
		std::printf("%d of %d frames (a face found in %d) chosen to cover the face's "
		            "appearance; ",
		            r->chosen, r->frames, r->facesFound);
	else
		std::printf("%d of %d tracked frames chosen where the model explains the face "
		            "worst (lowest confidence, %d frames apart at least); ",
		            r->chosen, r->frames, args.spacing);
	std::printf("%d with proposed landmarks (dlib, iBUG 68, to be reviewed), %zu earlier "
	            "labels kept, %d files of an earlier run removed; contact sheet %s\n",
	            r->proposed, r->kept.size(), r->removed, r->contactSheet.c_str());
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
	cmd->add_option("--from-track", args->fromTrack,
	                "The model's track of this video (track --out FILE.csv): pick the "
	                "frames it explains worst, to extend the model where it is weakest");
	cmd->add_option("--spacing", args->spacing,
	                "With --from-track: frames at least this far apart")
	        ->capture_default_str()
	        ->check(CLI::Range(1, 100000));
	cmd->add_flag("!--no-proposals", args->proposals, "Write the frames only, no landmarks");
	cmd->callback([args, &exitCode] { exitCode = runLabel(*args); });
}

} // namespace th::cli
