// talkinghead live: camera (or a replayed take) to avatar in real time, with
// live retargeting (Section 5.1) and any number of sinks at once.

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>

#include <pthread.h>
#include <unistd.h>

#include "app/cli.h"
#include "capture/source_factory.h"
#include "live/live_outputs.h"
#include "live/live_pipeline.h"
#include "platform/clock.h"
#include "tracking/face_detector.h"

namespace th::cli {

namespace {

struct LiveArgs {
	std::string model, video, audio = "auto", out, frames, json, vmc, v4l2Out, stats;
	std::string layout = "avatar";
	AvatarVideoOptions avatar;
	LiveOptions live;
	double duration = 0;
	bool everyFrame = false;
	bool quiet = false;
	bool noDetector = false;
};

// "in 250 out 248 drop 2 lost 0 conf 0.93 latency p50 21.4 p99 38.0 ms", the state
// when it is not plain running, and any sink in trouble.
std::string statusLine(LivePipeline &pipeline)
{
	std::string line;
	pipeline.stats().statusLine(line);
	const LiveState state = pipeline.state();
	if (state != LiveState::Running)
		line += std::string(" | ") + liveStateName(state);
	for (const SinkReport &s : pipeline.sinks()) {
		if (s.failed)
			line += " | " + s.name + " failed";
		else if (s.faults > 0)
			line += " | " + s.name + " " + std::to_string(s.faults) + " unsent";
	}
	return line;
}

int runLive(LiveArgs &args)
{
	if (int rc = refuseOutputsThatAreInputs(
	            { args.out, args.stats, args.frames },
	            { args.model, args.avatar.avatar == "default" ? "" : args.avatar.avatar }))
		return rc;
	auto say = [&](const std::string &what) {
		if (!args.quiet)
			std::fprintf(stderr, "live: %s\n", what.c_str());
	};

	// SIGINT and SIGTERM are taken by this thread alone (sigtimedwait below),
	// so every stage thread started later runs on undisturbed.
	sigset_t signals;
	sigemptyset(&signals);
	sigaddset(&signals, SIGINT);
	sigaddset(&signals, SIGTERM);
	pthread_sigmask(SIG_BLOCK, &signals, nullptr);

	const int64_t t0 = monotonicNs();
	Result<FaceModel> model = FaceModel::load(args.model);
	if (!model)
		return fail(model.error());

	SourceOptions sourceOptions;
	// A file or take replays at its real rate, unless every frame is wanted.
	sourceOptions.paced = !args.everyFrame;
	sourceOptions.paceClock = std::make_shared<PaceClock>();
	Result<std::unique_ptr<FrameSource>> video = openFrameSource(args.video, sourceOptions);
	if (!video)
		return fail(video.error());
	const FrameFormat format = (*video)->format();
	const std::string audioUri = audioUriFor(args.audio, args.video);
	Result<std::unique_ptr<AudioSource>> audioSource =
	        openAudioOption(args.audio, args.video, sourceOptions);
	if (!audioSource)
		return fail(audioSource.error());
	std::unique_ptr<AudioSource> audio = std::move(*audioSource);
	say("video " + args.video + " (" + std::to_string(format.width) + "x" +
	    std::to_string(format.height) + " " + format.pixelFormat + " at " +
	    std::to_string(static_cast<int>(std::lround(format.fps))) + " fps)" +
	    (audio ? ", audio " + audioUri + " (" + std::to_string(audio->format().sampleRate) +
	                     " Hz)"
	           : ", no audio"));

	args.live.avatar = args.avatar;
	args.live.dropFrames = !args.everyFrame;
	args.live.layout =
	        args.layout == "side-by-side" ? LiveLayout::SideBySide : LiveLayout::Avatar;
	const cv::Size size = LivePipeline::outputSizeFor(args.live, format);
	const double fps = format.fps > 0 ? format.fps : 25;
	Result<std::vector<std::unique_ptr<LiveSink>>> sinks =
	        openLiveOutputs({ args.out, args.frames, args.json, args.vmc, args.v4l2Out }, size,
	                        fps, audio ? audio->format() : AudioFormat{});
	if (!sinks)
		return fail(sinks.error());
	std::unique_ptr<StatsFile> statsFile;
	if (!args.stats.empty()) {
		Result<std::unique_ptr<StatsFile>> s = StatsFile::open(args.stats);
		if (!s)
			return fail(s.error());
		statsFile = std::move(*s);
	}
	std::function<std::unique_ptr<FaceDetector>()> detector;
	if (!args.noDetector)
		detector = [] {
			return std::unique_ptr<FaceDetector>(DlibFaceDetector::create(0));
		};
	Result<std::unique_ptr<LivePipeline>> made =
	        LivePipeline::create(*model, std::move(*video), std::move(audio), std::move(*sinks),
	                             args.live, detector);
	if (!made)
		return fail(made.error());
	LivePipeline &pipeline = **made;
	if (Status s = pipeline.start(); !s)
		return fail(s.error());
	char ready[64];
	std::snprintf(ready, sizeof(ready), "%.2f s",
	              static_cast<double>(monotonicNs() - t0) * 1e-9);
	say("running on " + pipeline.glRenderer() + ", ready in " + ready +
	    (args.duration > 0 ? "" : "; Ctrl-C stops and finishes the outputs"));

	const bool tty = !args.quiet && isatty(STDERR_FILENO);
	const int64_t statusEveryNs = tty ? 250'000'000 : 5'000'000'000;
	int64_t nextStatus = monotonicNs() + statusEveryNs;
	int64_t nextStats = monotonicNs() + 1'000'000'000;
	const int64_t endAt =
	        args.duration > 0 ? t0 + static_cast<int64_t>(args.duration * 1e9) : INT64_MAX;
	int signalsSeen = 0;
	std::string record;
	while (!pipeline.done()) {
		const timespec wait{ 0, 100'000'000 };
		const int sig = sigtimedwait(&signals, nullptr, &wait);
		if (sig == SIGINT || sig == SIGTERM) {
			if (++signalsSeen == 1) {
				if (tty)
					std::fputc('\n', stderr);
				say(std::string(sig == SIGINT ? "interrupted" : "terminated") +
				    ": finishing the outputs (again to abandon them)");
				pipeline.stop();
			} else {
				say("abandoned");
				std::_Exit(128 + sig);
			}
		}
		const int64_t now = monotonicNs();
		if (now >= endAt)
			pipeline.stop();
		if (!args.quiet && now >= nextStatus) {
			const std::string line = statusLine(pipeline);
			if (tty)
				std::fprintf(stderr, "\r\033[Klive: %s", line.c_str());
			else
				std::fprintf(stderr, "live: %s\n", line.c_str());
			nextStatus = now + statusEveryNs;
		}
		if (statsFile && now >= nextStats) {
			pipeline.stats().jsonRecord(now, record);
			if (Status s = statsFile->append(record); !s) {
				say(s.error().message() + "; no more stats records");
				statsFile.reset();
			}
			nextStats = now + 1'000'000'000;
		}
	}
	Status ended = pipeline.wait();
	if (tty)
		std::fputc('\n', stderr);
	if (statsFile) {
		pipeline.stats().jsonRecord(monotonicNs(), record);
		(void)statsFile->append(record);
	}
	say(statusLine(pipeline));
	int rc = kExitOk;
	for (const SinkReport &s : pipeline.sinks()) {
		if (s.failed) {
			std::fprintf(stderr, "talkinghead: %s: %s\n", s.name.c_str(),
			             s.error.c_str());
			rc = kExitFailure;
		} else {
			say(s.name + ": " + std::to_string(s.frames) + " frames" +
			    (s.dropped ? ", " + std::to_string(s.dropped) + " dropped" : "") +
			    (s.faults ? ", " + std::to_string(s.faults) + " not sent" : ""));
		}
	}
	if (!ended)
		return fail(ended.error());
	return rc;
}

} // namespace

void addLiveCommand(CLI::App &app, int &exitCode)
{
	auto args = std::make_shared<LiveArgs>();
	CLI::App *cmd = addCommand(
	        app, "live", "Track a camera (or a replayed take) live and drive the avatar",
	        "Track every frame of a camera or a replayed take live with the "
	        "inverse-compositional\n"
	        "AAM and retarget the face onto the 2.5D avatar (Section 5.1): b_s deforms the "
	        "mesh,\n"
	        "b_a textures it, the tracked pose places it. Stages run on their own threads;\n"
	        "video queues keep the newest frame (drops counted), audio is never dropped. Any\n"
	        "number of sinks at once: --out (MP4 with the captured sound), --frames (PNG),\n"
	        "--json (one line per frame), --vmc (VSeeFace, VTube Studio, Warudo...). A status\n"
	        "line on stderr; Ctrl-C (or SIGTERM) stops and finishes every output.\n"
	        "Files and takes replay at their real rate.");
	cmd->add_option("--model", args->model, "The speaker's face model")->required();
	cmd->add_option("--video", args->video,
	                "Frames: v4l2:/dev/videoN?..., libcamera:ID, take:CORPUS/ID, file:VIDEO")
	        ->required();
	cmd->add_option("--audio", args->audio,
	                "Sound: alsa:PCM?..., take:CORPUS/ID, file:WAV, none; auto: the take's "
	                "own sound when --video is a take, else none")
	        ->capture_default_str();
	cmd->add_option("--out", args->out, "MP4 of the output with the captured sound, in sync");
	cmd->add_option("--frames", args->frames, "Folder for every output frame as PNG");
	cmd->add_option("--json", args->json,
	                "One JSON line per frame (pose, b_s, b_a, landmarks, blendshapes, "
	                "confidence) to - (stdout) or a listening Unix socket");
	cmd->add_option("--vmc", args->vmc,
	                "HOST:PORT of a VMC receiver (OSC over UDP; VSeeFace listens on 39539)");
	cmd->add_option(
	           "--layout", args->layout,
	           "avatar, or side-by-side (the camera with the fitted mesh, then the avatar)")
	        ->capture_default_str()
	        ->check(CLI::IsMember({ "avatar", "side-by-side" }));
	cmd->add_option("--stats", args->stats, "A JSON stats record a second to this file");
	cmd->add_flag("--smooth", args->live.smooth,
	              "One Euro smoothing of the pose and b_s (steadier, ~1-2 frames of lag "
	              "when moving: docs/live.md)");
	cmd->add_flag("--every-frame", args->everyFrame,
	              "Drop nothing: a file or take is read as fast as the pipeline goes, "
	              "every frame reaching every sink (batch use, tests)");
	cmd->add_option("--duration", args->duration, "Stop after this many seconds (0: never)")
	        ->check(CLI::NonNegativeNumber);
	cmd->add_flag("--no-detector", args->noDetector,
	              "Re-initialise from the model's mean pose only (no face detector)");
	addAvatarOptions(*cmd, args->avatar);
	cmd->add_flag("-q,--quiet", args->quiet, "No status on stderr");
	cmd->callback([args, &exitCode] { exitCode = runLive(*args); });
}

} // namespace th::cli
