// talkinghead render: any face-space trajectory on the avatar (Section 5.1) —
// one `synth --params-out` wrote, or a tracked take's track.params, whose
// tracked pose then drives the avatar's (retargeting a recorded performance).

#include <cstdio>
#include <memory>

#include <opencv2/imgcodecs.hpp>

#include "app/cli.h"
#include "platform/output_set.h"
#include "platform/wav.h"
#include "render/avatar_video.h"
#include "render/frame_outputs.h"
#include "render/frame_sink.h"
#include "tracking/contact_sheet.h"
#include "tracking/face_model.h"
#include "tracking/parameter_track.h"

namespace th::cli {

namespace {

struct RenderArgs {
	std::string model, params, out, audio, framesOut, pose = "auto";
	AvatarVideoOptions avatar;
	bool quiet = false;
};

int runRender(const RenderArgs &args)
{
	if (int rc = refuseOutputsThatAreInputs(
	            { args.out }, { args.model, args.params, args.audio,
	                            args.avatar.avatar == "default" ? "" : args.avatar.avatar }))
		return rc;
	if (args.out.empty() && args.framesOut.empty())
		return fail("render needs --out or --frames-out", kExitUsage);
	// Written beside their targets, renamed into place when both are whole.
	OutputSet outputs;
	fs::path videoOut, framesOut;
	if (!args.out.empty()) {
		Result<fs::path> p = outputs.stageFile(args.out);
		if (!p)
			return fail(p.error());
		videoOut = *p;
	}
	if (!args.framesOut.empty()) {
		Result<fs::path> p = outputs.stageFolder(args.framesOut, isFrameFileName);
		if (!p)
			return fail(p.error());
		framesOut = *p;
	}
	Result<FaceModel> model = FaceModel::load(args.model);
	if (!model)
		return fail(model.error());
	Result<ParameterTrack> track = readParameterTrack(args.params, *model);
	if (!track)
		return fail(track.error());
	const bool tracked =
	        args.pose == "tracked" || (args.pose == "auto" && !track->pose.empty());
	if (tracked && track->pose.empty())
		return fail(args.params +
		                    ": --pose tracked needs a tracked trajectory (track.params)",
		            kExitUsage);
	AudioClip audio;
	if (!args.audio.empty()) {
		Result<AudioClip> a = readWav(args.audio);
		if (!a)
			return fail(a.error());
		audio = std::move(*a);
	}

	Result<std::unique_ptr<AvatarVideo>> video = AvatarVideo::create(*model, args.avatar);
	if (!video)
		return fail(video.error());

	VideoFileFormat format;
	format.width = (*video)->size().width;
	format.height = (*video)->size().height;
	format.fps = track->fps;
	format.audioRate = audio.sampleRate;
	format.audioChannels = audio.channels;
	Result<FrameSinks> sinks = openFrameOutputs(videoOut, framesOut, format);
	if (!sinks)
		return fail(outputs.explain(sinks.error()));
	if (Status r = (*video)->renderTrack(*model, *track, tracked, *sinks); !r)
		return fail(outputs.explain(r.error()));
	if (audio.sampleRate > 0)
		if (Status w = sinks->writeAudio(audio.samples); !w)
			return fail(outputs.explain(w.error()));
	if (Status w = sinks->close(); !w)
		return fail(outputs.explain(w.error()));
	if (Status c = outputs.commit(); !c)
		return fail(c.error());
	if (!args.quiet)
		std::printf("%zu frames at %g fps on the avatar (%s pose), %s\n", track->frames(),
		            track->fps, tracked ? "tracked" : "swept",
		            (*video)->glRenderer().c_str());
	return kExitOk;
}

} // namespace

void addRenderCommand(CLI::App &app, int &exitCode)
{
	auto args = std::make_shared<RenderArgs>();
	CLI::App *cmd = addCommand(
	        app, "render", "Render a face-space trajectory on the 2.5D avatar (Section 5.1)",
	        "Render a face-space trajectory on the 2.5D avatar (Section 5.1): b_s deforms the\n"
	        "mesh (Eqs. 4-5), b_a's shape-normalised image textures the face, and the pose is\n"
	        "the tracker's (a take's track.params: the recorded performance retargeted) or a\n"
	        "yaw sweep (--yaw; a CSV from `synth --params-out`).");
	cmd->add_option("--model", args->model, "The face model of the trajectory")->required();
	cmd->add_option("--params", args->params,
	                "The trajectory: a CSV (frame,time,bs0..,ba0..) or a take's track.params")
	        ->required();
	cmd->add_option("--out", args->out, "MP4 video (H.264, + AAC with --audio)");
	cmd->add_option("--audio", args->audio, "WAV sound track (e.g. the take's audio.wav)");
	cmd->add_option("--frames-out", args->framesOut, "Folder for every frame as PNG");
	cmd->add_option("--pose", args->pose,
	                "auto (tracked when the trajectory has poses), tracked, or sweep")
	        ->capture_default_str()
	        ->check(CLI::IsMember({ "auto", "tracked", "sweep" }));
	addAvatarOptions(*cmd, args->avatar);
	cmd->add_flag("-q,--quiet", args->quiet, "No summary on stdout");
	cmd->callback([args, &exitCode] { exitCode = runRender(*args); });
}

} // namespace th::cli
