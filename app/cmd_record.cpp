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
#include <termios.h>
#include <unistd.h>

#include "app/cli.h"
#include "capture/source_factory.h"
#include "capture/take_list.h"
#include "capture/take_recorder.h"
#include "fixtures/sentences/sentences.h"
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

// The terminal in "one key at a time" mode for as long as this lives; Ctrl-C
// still raises SIGINT.
class RawTerminal
{
public:
	explicit RawTerminal(int fd) : fd_(fd)
	{
		if (tcgetattr(fd_, &saved_) != 0)
			return;
		termios raw = saved_;
		raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
		raw.c_cc[VMIN] = 0;
		raw.c_cc[VTIME] = 0;
		active_ = tcsetattr(fd_, TCSANOW, &raw) == 0;
	}
	~RawTerminal()
	{
		if (active_)
			tcsetattr(fd_, TCSANOW, &saved_);
	}
	RawTerminal(const RawTerminal &) = delete;
	RawTerminal &operator=(const RawTerminal &) = delete;

private:
	int fd_;
	termios saved_{};
	bool active_ = false;
};

enum class Command { None, StartStop, Start, Stop, Redo, Skip, Quit };

Command commandOfKey(char c)
{
	switch (c) {
	case ' ':
	case '\n':
	case '\r':
		return Command::StartStop;
	case 'r':
		return Command::Redo;
	case 's':
		return Command::Skip;
	case 'q':
		return Command::Quit;
	default:
		return Command::None;
	}
}

Command commandOfLine(const std::string &line)
{
	if (line == "start")
		return Command::Start;
	if (line == "stop")
		return Command::Stop;
	if (line == "redo")
		return Command::Redo;
	if (line == "skip")
		return Command::Skip;
	if (line == "quit")
		return Command::Quit;
	return line.size() == 1 ? commandOfKey(line[0]) : Command::None;
}

// "[#######.....]" for a peak level in dBFS, from -60 to 0, 5 dB a mark.
std::string levelMeter(double db)
{
	constexpr int kWidth = 12;
	const int n = static_cast<int>(std::lround((std::clamp(db, -60.0, 0.0) + 60.0) / 5.0));
	return "[" + std::string(static_cast<size_t>(n), '#') +
	       std::string(static_cast<size_t>(kWidth - n), '.') + "]";
}

// "25.0 fps 0 drop 0 bad | mic [#######.....] -22 dB | recording take0001 0.40 s":
// under 80 columns, for a terminal over ssh.
std::string statusText(const RecorderStats &s, bool audio)
{
	char buf[256];
	std::snprintf(buf, sizeof buf, "%.1f fps %llu drop %llu bad", s.fps,
	              static_cast<unsigned long long>(s.dropped),
	              static_cast<unsigned long long>(s.corrupt));
	std::string line = buf;
	if (s.sourceLost)
		line += " CAMERA LOST (reopening)";
	if (audio) {
		std::snprintf(buf, sizeof buf, " | mic %s %3.0f dB", levelMeter(s.levelDb).c_str(),
		              s.levelDb);
		line += buf;
		if (s.levelDb > -0.5)
			line += " CLIPPING";
		if (s.overruns > 0)
			line += " " + std::to_string(s.overruns) + " overruns";
	}
	if (s.state != RecorderState::Idle) {
		std::snprintf(buf, sizeof buf, " | %s %s %.2f s", recorderStateName(s.state),
		              s.takeId.c_str(), s.takeSeconds);
		line += buf;
	}
	return line;
}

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

	// The prompts: the project's phonetically rich sentences unless given.
	std::vector<Prompt> prompts;
	if (!args.prompts.empty()) {
		Result<std::vector<Prompt>> p = readPromptList(args.prompts);
		if (!p)
			return fail(p.error());
		prompts = std::move(*p);
	} else {
		for (const std::string &s : fixtureSentences())
			prompts.push_back(Prompt{ "", s, 0 });
	}
	for (size_t i = 0; i < prompts.size(); i++)
		if (prompts[i].id.empty()) {
			char id[32];
			std::snprintf(id, sizeof id, "take%04zu", i + 1);
			prompts[i].id = id;
		}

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
	std::error_code ec;
	const bool exists = fs::exists(fs::path(args.corpus) / "corpus.json", ec);
	Result<Corpus> corpus = Error{ ErrorCode::Internal, "" };
	if (exists) {
		corpus = Corpus::open(args.corpus);
		if (!corpus)
			return fail(corpus.error());
		const RepairOutcome repaired = repairCorpusTakes(*corpus);
		if (repaired.failed > 0)
			std::fprintf(stderr,
			             "record: %zu interrupted take(s) could not be repaired; their "
			             "data stays (see above)\n",
			             repaired.failed);
	} else {
		CorpusInfo info;
		const FrameFormat &vf = (*video)->format();
		info.width = vf.width;
		info.height = vf.height;
		info.fps = vf.fps;
		info.audioRate = audio ? audio->format().sampleRate : 0;
		info.audioChannels = audio ? audio->format().channels : 1;
		info.speaker = args.speaker;
		corpus = Corpus::create(args.corpus, info);
		if (!corpus)
			return fail(corpus.error());
	}

	RecorderOptions options;
	auto recorder = TakeRecorder::create(*corpus, std::move(*video), std::move(audio), options);
	if (!recorder)
		return fail(recorder.error());
	TakeRecorder &rec = **recorder;
	const bool hasAudio = corpus->info().audioRate > 0;

	// Resume after the prompts already recorded.
	size_t next = 0;
	auto recorded = [&](const Prompt &p) {
		return fs::exists(corpus->takeDir(p.id), ec) ||
		       fs::exists(corpus->partialTakeDir(p.id), ec);
	};
	while (next < prompts.size() && recorded(prompts[next]))
		next++;
	if (next > 0)
		std::fprintf(stderr,
		             "record: %zu of %zu prompts already recorded; going on at %s\n", next,
		             prompts.size(),
		             next < prompts.size() ? prompts[next].id.c_str() : "the end");

	const bool interactive =
	        !args.plain && isatty(STDIN_FILENO) != 0 && isatty(STDERR_FILENO) != 0;
	std::unique_ptr<RawTerminal> raw;
	if (interactive)
		raw = std::make_unique<RawTerminal>(STDIN_FILENO);
	const int64_t maxFrames =
	        args.takeSeconds > 0
	                ? static_cast<int64_t>(std::llround(args.takeSeconds * corpus->info().fps))
	                : 0;

	auto showPrompt = [&] {
		if (next >= prompts.size())
			return;
		std::fprintf(stderr, "%srecord: prompt %zu/%zu (%s): \"%s\"\n",
		             interactive ? "\r\033[K" : "", next + 1, prompts.size(),
		             prompts[next].id.c_str(), prompts[next].text.c_str());
		if (interactive)
			std::fprintf(stderr, "  space: start/stop  r: redo  s: skip  q: quit\n");
	};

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

	int takesDone = 0;
	double secondsDone = 0;
	int failures = 0;
	bool takeOpen = false;
	bool quitting = false;
	bool stdinOpen = true;
	std::string lineBuffer;
	int64_t lastStatusNs = 0;
	int64_t lastSpeechNs = 0; // the speech that started the last automatic take

	auto report = [&](const TakeResult &r) {
		takeOpen = false;
		if (r.committed) {
			takesDone++;
			secondsDone += r.seconds;
			std::fprintf(stderr,
			             "%srecord: take %s: %lld frames, %.2f s, %llu dropped%s%s\n",
			             interactive ? "\r\033[K" : "", r.id.c_str(),
			             static_cast<long long>(r.frames), r.seconds,
			             static_cast<unsigned long long>(r.dropped),
			             r.error.empty() ? "" : "; ", r.error.c_str());
			next++;
			while (next < prompts.size() && recorded(prompts[next]))
				next++;
			showPrompt();
		} else if (r.error != "discarded") {
			failures++;
			std::fprintf(stderr, "%srecord: take %s not kept: %s\n",
			             interactive ? "\r\033[K" : "", r.id.c_str(), r.error.c_str());
		}
	};
	auto beginTake = [&](int64_t startAtNs = -1) {
		if (takeOpen || next >= prompts.size() ||
		    (args.count > 0 && takesDone >= args.count))
			return;
		TakeInfo info;
		info.id = prompts[next].id;
		info.transcript = prompts[next].text;
		info.source = args.video;
		if (Status s = rec.beginTake(info, maxFrames, startAtNs); !s) {
			std::fprintf(stderr, "record: %s\n", s.error().message().c_str());
			quitting = true;
			return;
		}
		takeOpen = true;
	};
	auto endTake = [&] {
		if (!takeOpen)
			return;
		Result<TakeResult> r = rec.endTake();
		if (r)
			report(*r);
		else
			takeOpen = false;
	};
	// Drops the take in progress; false when it had already ended by itself
	// (its set length, the source's end): then it is kept and reported.
	auto discard = [&] {
		if (rec.discardTake()) {
			takeOpen = false;
			return true;
		}
		if (std::optional<TakeResult> r = rec.takeEnded())
			report(*r);
		takeOpen = false;
		return false;
	};
	auto handle = [&](Command c) {
		switch (c) {
		case Command::None:
			break;
		case Command::StartStop:
			if (takeOpen)
				endTake();
			else
				beginTake();
			break;
		case Command::Start:
			beginTake();
			break;
		case Command::Stop:
			endTake();
			break;
		case Command::Redo:
			if (takeOpen) {
				if (!discard())
					break;
				std::fprintf(stderr, "%srecord: take %s discarded; again\n",
				             interactive ? "\r\033[K" : "",
				             prompts[next].id.c_str());
				beginTake();
			}
			break;
		case Command::Skip:
			if (takeOpen && !discard())
				break;
			if (next < prompts.size()) {
				std::fprintf(stderr, "%srecord: prompt %s skipped\n",
				             interactive ? "\r\033[K" : "",
				             prompts[next].id.c_str());
				next++;
				while (next < prompts.size() && recorded(prompts[next]))
					next++;
				showPrompt();
			}
			break;
		case Command::Quit:
			quitting = true;
			break;
		}
	};

	showPrompt();
	const char *ended = nullptr;
	while (!quitting) {
		if (args.count > 0 && takesDone >= args.count) {
			ended = "the takes asked for are recorded";
			break;
		}
		if (next >= prompts.size() && !takeOpen) {
			ended = "every prompt is recorded";
			break;
		}
		const RecorderStats stats = rec.stats();
		if (!stats.error.empty() && !takeOpen) {
			failures++;
			ended = "the source failed";
			break;
		}
		if (stats.videoEnded && !takeOpen) {
			ended = "the source ended";
			break;
		}
		if (std::optional<TakeResult> r = rec.takeEnded())
			report(*r);
		if (maxFrames > 0 && !takeOpen && !stats.videoEnded)
			beginTake();
		if (args.autoTakes && !stats.videoEnded) {
			// A take starts with speech (a little before it) and ends once the
			// speech has been followed by trailing silence.
			if (!takeOpen && stats.speaking && stats.speechStartNs > lastSpeechNs) {
				lastSpeechNs = stats.speechStartNs;
				beginTake(stats.speechStartNs -
				          static_cast<int64_t>(args.preRollSeconds * 1e9));
			} else if (takeOpen && !stats.speaking &&
			           stats.silenceStartNs > lastSpeechNs) {
				endTake();
			}
		}

		pollfd fds[2] = { { sigFd, POLLIN, 0 }, { STDIN_FILENO, POLLIN, 0 } };
		const int nfds = stdinOpen ? 2 : 1;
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
				char buf[256];
				const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
				if (n <= 0) {
					stdinOpen = false;
					// A last command without its newline still counts.
					if (!interactive && !lineBuffer.empty())
						handle(commandOfLine(lineBuffer));
					lineBuffer.clear();
					// No more commands: only takes of a set length can go on.
					if (maxFrames == 0 && !args.autoTakes && !interactive)
						quitting = true;
				}
				for (ssize_t i = 0; i < n; i++) {
					if (interactive) {
						handle(commandOfKey(buf[i]));
					} else if (buf[i] == '\n') {
						handle(commandOfLine(lineBuffer));
						lineBuffer.clear();
					} else if (lineBuffer.size() < 64) {
						lineBuffer += buf[i];
					}
				}
			}
		}
		const int64_t now = monotonicNs();
		if (now - lastStatusNs >= static_cast<int64_t>(args.statusSeconds * 1e9)) {
			lastStatusNs = now;
			checkFraming();
			std::string line = statusText(rec.stats(), hasAudio);
			if (!framing.empty())
				line += " | FRAMING: " + framing;
			if (interactive)
				std::fprintf(stderr, "\r\033[K%s", line.c_str());
			else
				std::fprintf(stderr, "record: %s\n", line.c_str());
		}
	}
	if (takeOpen)
		endTake();
	if (std::optional<TakeResult> r = rec.takeEnded())
		report(*r);
	rec.stop();
	const RecorderStats final = rec.stats();
	std::fprintf(stderr,
	             "%srecord: %d take%s, %.1f s recorded into %s; %llu frames dropped, %llu "
	             "corrupt, %llu audio overruns%s%s\n",
	             interactive ? "\r\033[K" : "", takesDone, takesDone == 1 ? "" : "s",
	             secondsDone, args.corpus.c_str(),
	             static_cast<unsigned long long>(final.dropped),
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
