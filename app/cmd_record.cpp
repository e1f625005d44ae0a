// talkinghead record: read prompts into a camera and a microphone, one take a
// prompt, into a corpus. A terminal interface that works over ssh: the prompt,
// the frame rate and drops, an audio level meter, and keys to start, stop,
// redo, skip and quit. Without a terminal (a script, a test) the same commands
// come as lines on stdin, or takes of a set length run by themselves.

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <poll.h>
#include <pthread.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include "app/cli.h"
#include "app/recording.h"
#include "capture/record_session.h"
#include "capture/source_factory.h"
#include "capture/take_recorder.h"
#include "platform/clock.h"
#include "tracking/async_face_detector.h"
#include "tracking/framing_check.h"

namespace th::cli {

namespace {

struct RecordArgs {
	std::string video, audio = "auto", corpus, prompts, speaker;
	double takeSeconds = 0;
	int count = 0;
	double statusSeconds = 0.5;
	bool plain = false;
	bool noFramingCheck = false;
	bool autoTakes = false;
	double lockExposure = -1;
	double preRollSeconds = 0.3;
};

int runRecord(RecordArgs &args)
{
	// Signals are read from a signalfd beside stdin, so that every capture
	// thread started later runs undisturbed.
	sigset_t signals;
	sigemptyset(&signals);
	sigaddset(&signals, SIGINT);
	sigaddset(&signals, SIGTERM);
	// An ssh session that drops: the take in progress is kept, as on SIGTERM.
	sigaddset(&signals, SIGHUP);
	pthread_sigmask(SIG_BLOCK, &signals, nullptr);
	const int sigFd = signalfd(-1, &signals, SFD_CLOEXEC | SFD_NONBLOCK);
	if (sigFd < 0)
		return fail(std::string("record: signalfd: ") + std::strerror(errno));
	struct FdCloser {
		int fd;
		~FdCloser() { ::close(fd); }
	} sigFdCloser{ sigFd };

	Result<std::vector<Prompt>> prompts = recordingPrompts(args.prompts);
	if (!prompts)
		return fail(prompts.error());

	// --lock-exposure is the v4l2: URI's lock_exposure parameter.
	if (args.lockExposure >= 0) {
		Result<SourceUri> uri = parseSourceUri(args.video);
		if (!uri || uri->scheme != "v4l2")
			return fail("record: --lock-exposure needs a v4l2: camera, not " +
			                    args.video,
			            kExitUsage);
		if (uri->query.count("lock_exposure"))
			return fail("record: give lock_exposure in the URI or --lock-exposure, not "
			            "both",
			            kExitUsage);
		args.video += (uri->query.empty() ? "?" : "&") + std::string("lock_exposure=") +
		              std::to_string(args.lockExposure);
	}

	// Replayed sources are paced as a camera would deliver them.
	SourceOptions sourceOptions;
	sourceOptions.paced = true;
	sourceOptions.paceClock = std::make_shared<PaceClock>();
	Result<std::unique_ptr<FrameSource>> video = openFrameSource(args.video, sourceOptions);
	if (!video)
		return fail(video.error());
	Result<std::unique_ptr<AudioSource>> audioSource =
	        openAudioOption(args.audio, args.video, sourceOptions);
	if (!audioSource)
		return fail(audioSource.error());
	std::unique_ptr<AudioSource> audio = std::move(*audioSource);

	// The corpus: made from the sources' formats, or opened and its partial
	// takes repaired.
	Result<Corpus> corpus = openRecordingCorpus(args.corpus, (*video)->format(), audio.get(),
	                                            args.speaker, "record");
	if (!corpus)
		return fail(corpus.error());

	RecorderOptions options;
	auto recorder = TakeRecorder::create(*corpus, std::move(*video), std::move(audio), options);
	if (!recorder)
		return fail(recorder.error());
	TakeRecorder &rec = **recorder;
	const bool hasAudio = corpus->info().audioRate > 0;

	const bool interactive =
	        !args.plain && isatty(STDIN_FILENO) != 0 && isatty(STDERR_FILENO) != 0;
	SessionOptions so;
	so.maxFrames =
	        args.takeSeconds > 0
	                ? static_cast<int64_t>(std::llround(args.takeSeconds * corpus->info().fps))
	                : 0;
	so.count = args.count;
	so.autoTakes = args.autoTakes;
	so.preRollNs = static_cast<int64_t>(args.preRollSeconds * 1e9);
	so.source = args.video;
	RecordSession session(rec, *corpus, std::move(*prompts), so);
	const size_t total = session.prompts().size();
	if (session.resumedAt() > 0)
		std::fprintf(stderr,
		             "record: %zu of %zu prompts already recorded; going on at %s\n",
		             session.resumedAt(), total,
		             session.next() < total ? session.prompts()[session.next()].id.c_str()
		                                    : "the end");
	CommandInput input(interactive);

	if (Status s = rec.start(); !s)
		return fail(s.error());

	// The framing check: dlib's detector, built and run on a side thread, on
	// a frame every status tick; the status line says when the face is not
	// found or touches an edge.
	std::unique_ptr<AsyncFaceDetector> detector;
	if (!args.noFramingCheck) {
		AsyncDetectorOptions o;
		o.maxAgeSeconds = std::max(2.0, 3 * args.statusSeconds);
		detector = std::make_unique<AsyncFaceDetector>(
		        [] { return std::unique_ptr<FaceDetector>(DlibFaceDetector::create(0)); },
		        o);
		rec.requestFrame();
	}
	std::vector<uint8_t> checkJpeg;
	cv::Mat checkImage;
	std::string framing;
	auto checkFraming = [&] {
		if (!detector || !rec.takeFrame(checkJpeg, checkImage))
			return;
		if (!checkJpeg.empty())
			checkImage = cv::imdecode(checkJpeg, cv::IMREAD_COLOR);
		if (!checkImage.empty()) {
			const std::vector<FaceBox> boxes = detector->detect(checkImage);
			// Before the detector's first result there is nothing to say.
			if (detector->ready() && detector->finished() > 0)
				framing = framingWarning(boxes, checkImage.size());
		}
		rec.requestFrame();
	};

	int failures = 0;
	bool quitting = false;
	int64_t lastStatusNs = 0;
	session.announce();
	const char *ended = nullptr;
	while (!quitting) {
		printSessionEvents(session, "record", interactive);
		if (session.quitRequested())
			break;
		if (session.finished()) {
			ended = args.count > 0 && session.takesKept() >= args.count
			                ? "the takes asked for are recorded"
			                : "every prompt is recorded";
			break;
		}
		const RecorderStats stats = rec.stats();
		if (!stats.error.empty() && !session.takeOpen()) {
			failures++;
			ended = "the source failed";
			break;
		}
		if (stats.videoEnded && !session.takeOpen()) {
			ended = "the source ended";
			break;
		}
		session.poll(stats);

		pollfd fds[2] = { { sigFd, POLLIN, 0 }, { STDIN_FILENO, POLLIN, 0 } };
		const int nfds = input.open() ? 2 : 1;
		if (::poll(fds, static_cast<nfds_t>(nfds), 50) > 0) {
			if (fds[0].revents & POLLIN) {
				signalfd_siginfo info{};
				if (::read(sigFd, &info, sizeof info) == sizeof info) {
					std::fprintf(stderr, "%srecord: %s; finishing\n",
					             interactive ? "\r\033[K" : "",
					             info.ssi_signo == SIGINT ? "interrupted"
					             : info.ssi_signo == SIGHUP
					                     ? "the terminal hung up"
					                     : "terminated");
					ended = nullptr;
					quitting = true;
				}
			}
			if (nfds == 2 && (fds[1].revents & (POLLIN | POLLHUP))) {
				for (SessionCommand c : input.read())
					session.handle(c);
				// No more commands: only takes of a set length or started by
				// speech can go on.
				if (!input.open() && so.maxFrames == 0 && !args.autoTakes &&
				    !interactive)
					quitting = true;
			}
		}
		const int64_t now = monotonicNs();
		if (now - lastStatusNs >= static_cast<int64_t>(args.statusSeconds * 1e9)) {
			lastStatusNs = now;
			checkFraming();
			std::string line = recorderStatusText(rec.stats(), hasAudio);
			if (!framing.empty())
				line += " | FRAMING: " + framing;
			if (interactive)
				std::fprintf(stderr, "\r\033[K%s", line.c_str());
			else
				std::fprintf(stderr, "record: %s\n", line.c_str());
		}
	}
	session.close();
	printSessionEvents(session, "record", interactive);
	failures += session.takesFailed();
	rec.stop();
	const RecorderStats final = rec.stats();
	std::fprintf(stderr,
	             "%srecord: %d take%s, %.1f s recorded into %s; %llu frames dropped, %llu "
	             "corrupt, %llu audio overruns%s%s\n",
	             interactive ? "\r\033[K" : "", session.takesKept(),
	             session.takesKept() == 1 ? "" : "s", session.secondsKept(),
	             args.corpus.c_str(), static_cast<unsigned long long>(final.dropped),
	             static_cast<unsigned long long>(final.corrupt),
	             static_cast<unsigned long long>(final.overruns), ended ? "; " : "",
	             ended ? ended : "");
	if (!final.error.empty()) {
		std::fprintf(stderr, "talkinghead: %s\n", final.error.c_str());
		return kExitFailure;
	}
	return failures > 0 ? kExitFailure : kExitOk;
}

} // namespace

void addRecordCommand(CLI::App &app, int &exitCode)
{
	auto args = std::make_shared<RecordArgs>();
	CLI::App *cmd = addCommand(
	        app, "record", "Record a corpus: prompts read into a camera and a microphone",
	        "Record one take a prompt into CORPUS (made from the sources' formats when new;\n"
	        "takes an earlier session left unfinished are repaired first, and prompts\n"
	        "already recorded are skipped). MJPEG frames are stored as the camera\n"
	        "delivered them, with the device's frame times and the audio from the first\n"
	        "frame on.\n"
	        "On a terminal: space starts and stops a take, r redoes it, s skips the\n"
	        "prompt, q quits; the status line shows the frame rate, drops and the audio\n"
	        "level, and warns when the face detector finds no face or the face touches an\n"
	        "edge of the frame. Without one, stdin takes the lines start, stop, redo, skip and "
	        "quit,\n"
	        "and a status line is printed twice a second. With --take-seconds, takes of\n"
	        "that length follow one another by themselves; with --auto, a take starts\n"
	        "when the speaker starts speaking and ends after 0.7 s of silence.\n"
	        "SIGINT or SIGTERM ends the take in progress (kept, with what was said) and\n"
	        "exits. A killed recorder loses at most the last quarter second of its take:\n"
	        "the next start, or `corpus repair`, finishes it.");
	cmd->add_option("--video", args->video,
	                "Camera or replayed video: v4l2:/dev/video0?width=640&height=480&fps=30, "
	                "libcamera:0, take:CORPUS/ID, file:VIDEO")
	        ->required();
	cmd->add_option("--audio", args->audio,
	                "Microphone: alsa:default?rate=48000&channels=1, a take or WAV; none; "
	                "auto (the take's own audio when --video is a take, else none)")
	        ->capture_default_str();
	cmd->add_option("--corpus", args->corpus, "The corpus to record into (made if missing)")
	        ->required();
	cmd->add_option("--prompts", args->prompts,
	                "Prompts, one a line: TEXT or ID<TAB>TEXT (default: the project's "
	                "phonetically rich sentences)");
	cmd->add_option("--speaker", args->speaker, "The speaker's name, for a new corpus");
	cmd->add_option("--take-seconds", args->takeSeconds,
	                "Takes of this length, one after another, without keys")
	        ->check(CLI::Range(0.04, 600.0));
	cmd->add_option("--count", args->count, "Stop after this many takes (0: every prompt)")
	        ->check(CLI::NonNegativeNumber);
	cmd->add_option("--status-seconds", args->statusSeconds, "How often the status is shown")
	        ->capture_default_str()
	        ->check(CLI::Range(0.05, 60.0));
	cmd->add_option("--lock-exposure", args->lockExposure,
	                "Lock the camera's exposure, gain and white balance this many seconds "
	                "after it starts (v4l2: cameras): the appearance model needs fixed light")
	        ->check(CLI::Range(0.0, 3600.0));
	cmd->add_flag("--auto", args->autoTakes,
	              "Start a take when speech begins (with --pre-roll before it) and end it "
	              "after trailing silence");
	cmd->add_option("--pre-roll", args->preRollSeconds,
	                "With --auto, seconds before the speech a take starts")
	        ->capture_default_str()
	        ->check(CLI::Range(0.0, 1.0));
	cmd->add_flag("--no-framing-check", args->noFramingCheck,
	              "Do not run the face detector on the live frames to warn when the face "
	              "leaves the frame");
	cmd->add_flag("--plain", args->plain,
	              "Line commands on stdin and status lines, even on a terminal");
	cmd->callback([args, &exitCode] { exitCode = runRecord(*args); });
}

} // namespace th::cli
