// talkinghead live: camera (or a replayed take) to avatar in real time, with
// live retargeting (Section 5.1) and any number of sinks at once.

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "app/cli.h"
#include "app/recording.h"
#include "capture/capture_tee.h"
#include "capture/record_session.h"
#include "capture/source_factory.h"
#include "capture/take_recorder.h"
#include "live/codebook_grower.h"
#include "live/live_outputs.h"
#include "live/live_pipeline.h"
#include "live/preview_window.h"
#include "live/speech_driver.h"
#include "live/spoken_text.h"
#include "live/text_driver.h"
#include "platform/clock.h"
#include "synth/codebook.h"
#include "tracking/face_detector.h"

namespace th::cli {

namespace {

struct LiveArgs {
	std::string model, video, audio = "auto", out, frames, json, vmc, v4l2Out, stats, play;
	std::string layout = "avatar";
	// --drive speech: the avatar speaks what the microphone hears; --drive
	// text: what is typed, in espeak-ng's voice.
	std::string drive = "camera", codebook, acousticModel;
	double lagMs = IncrementalSynthesisOptions{}.lagSeconds * 1000;
	std::string text = "-", voice = "en-us";
	AvatarVideoOptions avatar;
	LiveOptions live;
	// --record: takes recorded while the avatar runs, and the codebook grown.
	std::string record, prompts, extend;
	double takeSeconds = 0;
	bool autoTakes = false;
	double duration = 0;
	bool everyFrame = false;
	bool preview = false;
	bool quiet = false;
	bool noDetector = false;
};

// The lines --drive text speaks: read from stdin, a file (a named pipe too)
// or a listening Unix socket (an assistant's, as --json connects to one) on a
// thread of its own, each handed to the voice; the voice is closed at the end
// of the input (the socket's peer closing it). poll() with a timeout, so that
// stopping never waits on a read.
class TextInput
{
public:
	// Opens `path` ("-": stdin; a socket is connected to). NotFound or Io
	// naming the file.
	static Result<std::unique_ptr<TextInput>> open(const std::string &path,
	                                               std::shared_ptr<SpokenText> voice)
	{
		int fd = STDIN_FILENO;
		struct stat st {
		};
		if (path != "-" && ::stat(path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode)) {
			sockaddr_un address{};
			address.sun_family = AF_UNIX;
			if (path.size() >= sizeof(address.sun_path))
				return Error{ ErrorCode::InvalidArgument,
					      "--text " + path + ": a socket path of under " +
					              std::to_string(sizeof(address.sun_path)) +
					              " bytes" };
			std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
			fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
			if (fd < 0)
				return Error{ ErrorCode::Io,
					      "--text " + path + ": " + std::strerror(errno) };
			if (::connect(fd, reinterpret_cast<const sockaddr *>(&address),
			              sizeof(address)) != 0) {
				const int err = errno;
				::close(fd);
				return Error{ ErrorCode::NotFound,
					      "--text " + path + ": nothing listening there (" +
					              std::strerror(err) + ")" };
			}
			::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
		} else if (path != "-") {
			fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
			if (fd < 0)
				return Error{ errno == ENOENT ? ErrorCode::NotFound : ErrorCode::Io,
					      "--text " + path + ": " + std::strerror(errno) };
		}
		return std::unique_ptr<TextInput>(new TextInput(fd, path, std::move(voice)));
	}
	~TextInput()
	{
		stop_ = true;
		if (thread_.joinable())
			thread_.join();
		if (fd_ != STDIN_FILENO)
			::close(fd_);
	}
	void start()
	{
		thread_ = std::thread([this] { run(); });
	}
	// What went wrong since the last call (lines refused, a failed read).
	std::vector<std::string> problems()
	{
		std::lock_guard lock(mutex_);
		return std::exchange(problems_, {});
	}
	uint64_t lines() const { return lines_.load(); }

private:
	TextInput(int fd, std::string path, std::shared_ptr<SpokenText> voice)
	        : fd_(fd), path_(std::move(path)), voice_(std::move(voice))
	{}
	void problem(const std::string &what)
	{
		std::lock_guard lock(mutex_);
		problems_.push_back(what);
	}
	void line(std::string &text)
	{
		if (!text.empty() && text.back() == '\r')
			text.pop_back();
		if (text.find_first_not_of(" \t") != std::string::npos) {
			// A full voice: the line waits for room (the input is read no
			// further meanwhile), rather than be lost.
			Status s = voice_->say(text);
			while (!s && s.error().code() == ErrorCode::Transient && !stop_) {
				std::this_thread::sleep_for(std::chrono::milliseconds(50));
				s = voice_->say(text);
			}
			if (!s && !stop_)
				problem(s.error().message());
			else if (s)
				++lines_;
		}
		text.clear();
	}
	void run()
	{
		std::string pending;
		char buf[4096];
		while (!stop_) {
			pollfd p{ fd_, POLLIN, 0 };
			const int r = ::poll(&p, 1, 100);
			if (r < 0 && errno == EINTR)
				continue;
			if (r == 0)
				continue;
			const ssize_t n = r > 0 ? ::read(fd_, buf, sizeof buf) : -1;
			if (n < 0 && (errno == EAGAIN || errno == EINTR))
				continue;
			if (n < 0)
				problem("--text " + path_ + ": " + std::strerror(errno));
			if (n <= 0)
				break; // the end of the text
			for (ssize_t i = 0; i < n; ++i) {
				if (buf[i] == '\n')
					line(pending);
				else if (pending.size() < kMaxLine)
					pending.push_back(buf[i]);
			}
		}
		if (!stop_ && !pending.empty())
			line(pending);
		voice_->close();
	}

	static constexpr size_t kMaxLine = 64 * 1024;
	int fd_;
	std::string path_;
	std::shared_ptr<SpokenText> voice_;
	std::thread thread_;
	std::atomic<bool> stop_{ false };
	std::atomic<uint64_t> lines_{ 0 };
	std::mutex mutex_;
	std::vector<std::string> problems_;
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
	// The file a source URI reads, if it reads one (a device or a take is
	// never an output's path).
	auto sourceFile = [](const std::string &uri) {
		Result<SourceUri> u = parseSourceUri(uri);
		return u && u->scheme == "file" ? u->path : std::string();
	};
	auto notStdio = [](const std::string &path) { return path == "-" ? "" : path; };
	if (int rc = refuseOutputsThatAreInputs(
	            { args.out, args.stats, args.frames, args.extend, notStdio(args.json) },
	            { args.model, args.codebook,
	              args.avatar.avatar == "default" ? "" : args.avatar.avatar,
	              notStdio(args.text), args.prompts, sourceFile(args.video),
	              sourceFile(args.audio) }))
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
	const bool driven = args.drive == "speech" || args.drive == "text";
	Result<FaceModel> model = FaceModel::load(args.model);
	if (!model)
		return fail(model.error());
	if (args.live.tracker.predictorRestart) {
		if (driven || args.noDetector)
			return fail(
			        "--predictor-restart restarts the camera drive's tracker in the "
			        "face detector's boxes: not with " +
			                (driven ? "--drive " + args.drive
			                        : std::string("--no-detector")),
			        kExitUsage);
		if (!model->predictorMapping())
			return fail(args.model + ": the model maps no landmark predictor (train it "
			                         "with --predictor-mapping)",
			            kExitUsage);
	}

	SourceOptions sourceOptions;
	// A file or take replays at its real rate, unless every frame is wanted.
	sourceOptions.paced = !args.everyFrame;
	sourceOptions.paceClock = std::make_shared<PaceClock>();
	std::unique_ptr<FrameSource> video;
	FrameFormat format;
	std::string audioUri;
	std::unique_ptr<AudioSource> audio;
	std::optional<Codebook> codebook; // --drive speech; outlives the pipeline
	std::unique_ptr<FaceDriver> driver;
	std::unique_ptr<TextInput> textInput;
	std::optional<Corpus> corpus;
	std::unique_ptr<TakeRecorder> recorder;
	std::shared_ptr<CaptureTee> tee;
	std::unique_ptr<RecordSession> session;
	std::unique_ptr<TrackLog> trackLog;
	std::unique_ptr<CodebookGrower> grower;
	if (args.drive == "text") {
		SpokenTextOptions vo;
		vo.voice = args.voice;
		vo.leadSeconds = args.lagMs / 1000.0;
		vo.paced = !args.everyFrame;
		Result<std::shared_ptr<SpokenText>> v = SpokenText::create(vo);
		if (!v)
			return fail(v.error());
		Result<std::unique_ptr<TextInput>> in = TextInput::open(args.text, *v);
		if (!in)
			return fail(in.error());
		textInput = std::move(*in);
		audio = (*v)->audioSource();
		audioUri = audio->uri();
		Result<Codebook> cb = Codebook::load(args.codebook);
		if (!cb)
			return fail(cb.error());
		codebook.emplace(std::move(*cb));
		TextDriverOptions to;
		to.synthesis.lagSeconds = args.lagMs / 1000.0;
		to.lossless = args.everyFrame;
		Result<std::unique_ptr<TextDriver>> d =
		        TextDriver::create(*codebook, *model, *v, to);
		if (!d)
			return fail(d.error());
		driver = std::move(*d);
		format.fps = codebook->fps() > 0 ? codebook->fps() : 25;
		say("drive " + driver->describe() + "; lines from " +
		    (args.text == "-" ? std::string("stdin") : args.text) + ", spoken at " +
		    std::to_string(audio->format().sampleRate) + " Hz");
	} else if (driven) {
		audioUri = audioUriFor(args.audio, args.video);
		if (audioUri == "none")
			return fail("live: --drive speech needs the sound to listen to (--audio "
			            "alsa:PCM, file:WAV or take:CORPUS/ID)",
			            kExitUsage);
		Result<std::unique_ptr<AudioSource>> a = openAudioSource(audioUri, sourceOptions);
		if (!a)
			return fail(a.error());
		audio = std::move(*a);
		Result<Codebook> cb = Codebook::load(args.codebook);
		if (!cb)
			return fail(cb.error());
		codebook.emplace(std::move(*cb));
		SpeechDriverOptions so;
		so.synthesis.lagSeconds = args.lagMs / 1000.0;
		if (!args.acousticModel.empty())
			so.recognizer.modelDir = args.acousticModel;
		so.lossless = args.everyFrame;
		// Unpaced, the sound runs ahead of the avatar by no more than the
		// ring: within what an MP4 keeps before its first frame.
		if (args.everyFrame)
			so.ringSeconds = 2;
		Result<std::unique_ptr<SpeechDriver>> d =
		        SpeechDriver::create(*codebook, *model, so);
		if (!d)
			return fail(d.error());
		driver = std::move(*d);
		format.fps = codebook->fps() > 0 ? codebook->fps() : 25;
		say("drive " + driver->describe() + "; audio " + audioUri + " (" +
		    std::to_string(audio->format().sampleRate) + " Hz)");
	} else {
		Result<std::unique_ptr<FrameSource>> opened =
		        openFrameSource(args.video, sourceOptions);
		if (!opened)
			return fail(opened.error());
		video = std::move(*opened);
		format = video->format();
		audioUri = audioUriFor(args.audio, args.video);
		Result<std::unique_ptr<AudioSource>> audioSource =
		        openAudioOption(args.audio, args.video, sourceOptions);
		if (!audioSource)
			return fail(audioSource.error());
		audio = std::move(*audioSource);
		// --record: the recorder owns the sources, and the pipeline gets what it
		// captures through a tee (capture/capture_tee.h): one camera, two consumers.
		if (!args.record.empty()) {
			if (!audio)
				return fail("live: --record needs the sound (--audio): a take is "
				            "aligned to "
				            "its transcript from its audio",
				            kExitUsage);
			Result<std::vector<Prompt>> prompts = recordingPrompts(args.prompts);
			if (!prompts)
				return fail(prompts.error());
			Result<Corpus> c =
			        openRecordingCorpus(args.record, format, audio.get(), "", "live");
			if (!c)
				return fail(c.error());
			corpus.emplace(std::move(*c));
			const bool grabs = video->grabs();
			const AudioFormat audioFormat = audio->format();
			Result<std::unique_ptr<TakeRecorder>> r =
			        TakeRecorder::create(*corpus, std::move(video), std::move(audio));
			if (!r)
				return fail(r.error());
			recorder = std::move(*r);
			TeeOptions teeOptions;
			teeOptions.lossless = args.everyFrame;
			tee = std::make_shared<CaptureTee>(format, args.video, grabs, audioFormat,
			                                   audioUri, teeOptions);
			recorder->setMonitor(tee);
			video = CaptureTee::frameSource(tee);
			audio = CaptureTee::audioSource(tee);
			// Five minutes of fits: a longer take loses its start (reported).
			const double fps = format.fps > 0 ? format.fps : 25;
			trackLog = std::make_unique<TrackLog>(
			        *model, static_cast<size_t>(std::lround(300 * fps)));
			GrowerOptions grow;
			grow.codebook = args.extend;
			Result<std::unique_ptr<CodebookGrower>> g =
			        CodebookGrower::create(args.record, *model, *trackLog, grow);
			if (!g)
				return fail(g.error());
			grower = std::move(*g);
			SessionOptions so;
			so.maxFrames =
			        args.takeSeconds > 0
			                ? static_cast<int64_t>(std::llround(args.takeSeconds * fps))
			                : 0;
			so.autoTakes = args.autoTakes;
			so.preRollNs = 300'000'000;
			so.source = args.video;
			session = std::make_unique<RecordSession>(*recorder, *corpus,
			                                          std::move(*prompts), so);
			if (session->resumedAt() > 0)
				say(std::to_string(session->resumedAt()) + " of " +
				    std::to_string(session->prompts().size()) +
				    " prompts already recorded");
		}
		say("video " + args.video + " (" + std::to_string(format.width) + "x" +
		    std::to_string(format.height) + " " + format.pixelFormat + " at " +
		    std::to_string(static_cast<int>(std::lround(format.fps))) + " fps)" +
		    (audio ? ", audio " + audioUri + " (" +
		                     std::to_string(audio->format().sampleRate) + " Hz)"
		           : ", no audio"));
	}
	args.live.avatar = args.avatar;
	args.live.dropFrames = !args.everyFrame;
	args.live.layout =
	        args.layout == "side-by-side" ? LiveLayout::SideBySide : LiveLayout::Avatar;
	const cv::Size size =
	        driven ? cv::Size(args.live.avatar.render.width, args.live.avatar.render.height)
	               : LivePipeline::outputSizeFor(args.live, format);
	const double fps = format.fps > 0 ? format.fps : 25;
	Result<std::vector<std::unique_ptr<LiveSink>>> sinks =
	        openLiveOutputs({ args.out, args.frames, args.json, args.vmc, args.v4l2Out,
	                          args.preview, args.play },
	                        size, fps, audio ? audio->format() : AudioFormat{});
	if (!sinks)
		return fail(sinks.error());
	// Closing the preview window is the user asking to stop.
	const PreviewWindow *preview = nullptr;
	for (const std::unique_ptr<LiveSink> &s : *sinks)
		if (auto *p = dynamic_cast<const PreviewWindow *>(s.get()))
			preview = p;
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
	        driven ? LivePipeline::createDriven(*model, std::move(driver), std::move(audio),
	                                            std::move(*sinks), args.live)
	               : LivePipeline::create(*model, std::move(video), std::move(audio),
	                                      std::move(*sinks), args.live, detector);
	if (!made)
		return fail(made.error());
	LivePipeline &pipeline = **made;
	if (trackLog)
		pipeline.setTrackListener(trackLog.get());
	if (Status s = pipeline.start(); !s)
		return fail(s.error());
	if (textInput)
		textInput->start();
	// A replayed take or file, without other take controls, is recorded
	// whole: its take begins before the first frame is read.
	const bool replay = [&] {
		Result<SourceUri> u = parseSourceUri(args.video);
		return u && (u->scheme == "take" || u->scheme == "file");
	}();
	const bool keys =
	        session && !args.quiet && isatty(STDIN_FILENO) != 0 && isatty(STDERR_FILENO) != 0;
	std::unique_ptr<CommandInput> input;
	if (session) {
		session->announce();
		if (replay && args.takeSeconds <= 0 && !args.autoTakes)
			session->handle(SessionCommand::Start);
		if (Status s = recorder->start(); !s) {
			pipeline.stop();
			return fail(s.error());
		}
		input = std::make_unique<CommandInput>(keys);
	}
	char ready[64];
	std::snprintf(ready, sizeof(ready), "%.2f s",
	              static_cast<double>(monotonicNs() - t0) * 1e-9);
	say("running on " + pipeline.glRenderer() + ", ready in " + ready +
	    (args.duration > 0 ? "" : "; Ctrl-C stops and finishes the outputs"));
	if (textInput && args.text == "-" && isatty(STDIN_FILENO))
		say("type a line and Enter to have it spoken; Ctrl-D when done");

	const bool tty = !args.quiet && isatty(STDERR_FILENO);
	const int64_t statusEveryNs = tty ? 250'000'000 : 5'000'000'000;
	int64_t nextStatus = monotonicNs() + statusEveryNs;
	int64_t nextStats = monotonicNs() + 1'000'000'000;
	const int64_t endAt =
	        args.duration > 0 ? t0 + static_cast<int64_t>(args.duration * 1e9) : INT64_MAX;
	int signalsSeen = 0;
	std::string record;
	int takeFailures = 0;
	bool allRecorded = false;
	bool previewClosed = false;
	// A line above the status line, which a terminal shows in place.
	auto sayNow = [&](const std::string &what) {
		if (tty)
			std::fputs("\r\033[K", stderr);
		say(what);
	};
	// Events of the session: shown, and the takes kept handed to the grower.
	auto sessionEvents = [&] {
		if (!session)
			return;
		const std::vector<SessionEvent> events = session->events();
		printSessionEvents(events, *session, "live", tty);
		for (const SessionEvent &e : events)
			if (e.kind == SessionEvent::Kind::Kept)
				grower->add(e.take.id);
		while (std::optional<GrownTake> g = grower->result()) {
			if (!g->ok) {
				takeFailures++;
				sayNow("take " + g->id + " not added: " + g->error);
				continue;
			}
			char buf[256];
			std::snprintf(buf, sizeof buf,
			              "take %s: %lld frames tracked live%s, %zu phones",
			              g->id.c_str(), static_cast<long long>(g->frames - g->missing),
			              g->missing ? (" (" + std::to_string(g->missing) +
			                            " not seen by the tracker)")
			                                   .c_str()
			                         : "",
			              g->labels);
			std::string line = buf;
			if (g->inCodebook) {
				std::snprintf(buf, sizeof buf,
				              "; the codebook has %zu take%s, %zu phone segments, "
				              "%d of %d phones (%.1f s)",
				              g->codebookTakes, g->codebookTakes == 1 ? "" : "s",
				              g->codebookSegments, g->observedPhones, kPhoneCount,
				              g->seconds);
				line += buf;
			}
			sayNow(line);
		}
	};
	// Ends the recording (the take in progress is kept) and then the pipeline.
	auto stopAll = [&] {
		if (session) {
			session->close();
			sessionEvents();
			// Nothing may wait for the pipeline any more (a lossless tee).
			tee->close();
			recorder->stop();
		}
		pipeline.stop();
	};
	while (!pipeline.done()) {
		if (input && input->open()) {
			pollfd fd{ STDIN_FILENO, POLLIN, 0 };
			if (::poll(&fd, 1, 50) > 0 && (fd.revents & (POLLIN | POLLHUP)))
				for (SessionCommand c : input->read())
					session->handle(c);
		}
		const timespec wait{ 0, input && input->open() ? 0 : 100'000'000 };
		const int sig = sigtimedwait(&signals, nullptr, &wait);
		if (sig == SIGINT || sig == SIGTERM) {
			if (++signalsSeen == 1) {
				if (tty)
					std::fputc('\n', stderr);
				say(std::string(sig == SIGINT ? "interrupted" : "terminated") +
				    ": finishing the outputs (again to abandon them)");
				stopAll();
			} else {
				say("abandoned");
				std::_Exit(128 + sig);
			}
		}
		const int64_t now = monotonicNs();
		if (now >= endAt)
			stopAll();
		if (preview && preview->closed() && !previewClosed) {
			previewClosed = true;
			sayNow("the preview window was closed: finishing the outputs");
			stopAll();
		}
		if (session) {
			session->poll(recorder->stats());
			sessionEvents();
			if (session->quitRequested())
				stopAll();
			if (session->finished() && !allRecorded &&
			    pipeline.state() == LiveState::Running) {
				allRecorded = true;
				sayNow("every prompt is recorded; the avatar goes on");
			}
		}
		if (textInput)
			for (const std::string &p : textInput->problems())
				sayNow(p);
		if (!args.quiet && now >= nextStatus) {
			std::string line = statusLine(pipeline);
			if (recorder) {
				const RecorderStats r = recorder->stats();
				if (r.state != RecorderState::Idle) {
					char buf[96];
					std::snprintf(buf, sizeof buf, " | %s %s %.1f s",
					              recorderStateName(r.state), r.takeId.c_str(),
					              r.takeSeconds);
					line += buf;
				}
				if (const size_t n = grower->pending())
					line += " | adding " + std::to_string(n) + " take" +
					        (n == 1 ? "" : "s");
			}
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
	if (session) {
		// The source ended: its last take ends with it, and the tracker has
		// fitted every frame it will.
		stopAll();
		trackLog->close();
		grower->finish();
		sessionEvents();
		takeFailures += session->takesFailed();
		say(std::to_string(session->takesKept()) + " take" +
		    (session->takesKept() == 1 ? "" : "s") + " recorded into " + args.record +
		    (args.extend.empty() ? "" : ", the codebook is " + args.extend));
	}
	Status ended = pipeline.wait();
	if (tty)
		std::fputc('\n', stderr);
	if (textInput) {
		for (const std::string &p : textInput->problems())
			say(p);
		say(std::to_string(textInput->lines()) + " line" +
		    (textInput->lines() == 1 ? "" : "s") + " spoken");
	}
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
	if (takeFailures > 0)
		rc = kExitFailure;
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
	        "Files and takes replay at their real rate.\n"
	        "--record CORPUS records takes while the avatar runs, as `record` does (keys on a\n"
	        "terminal, else the lines start, stop, redo, skip, quit on stdin; --take-seconds;\n"
	        "--auto); a replayed take or file is recorded whole. Each take kept is aligned\n"
	        "to its prompt, its live tracking stored as track.params (no second pass), and\n"
	        "with --extend CODEBOOK appended to the codebook, saved after every take.\n"
	        "--drive speech --codebook CODEBOOK --audio URI needs no camera: the avatar "
	        "speaks\n"
	        "what the microphone hears, the speaker's own visual speech --lag behind the "
	        "sound\n"
	        "(streaming phone recognition, incremental unit selection; docs/speech.md).\n"
	        "--drive text --codebook CODEBOOK speaks the lines of --text (stdin, a file or a\n"
	        "named pipe) in espeak-ng's voice, the avatar's mouth in step with the sound: a\n"
	        "talking avatar for an assistant.");
	cmd->add_option("--model", args->model, "The speaker's face model")->required();
	cmd->add_option("--video", args->video,
	                "Frames: v4l2:/dev/videoN?..., libcamera:ID, take:CORPUS/ID, file:VIDEO "
	                "(the camera drive)");
	cmd->add_option("--drive", args->drive,
	                "What drives the avatar: camera (tracked), speech (the phone "
	                "recogniser on --audio and the --codebook's visual speech), or text "
	                "(lines spoken by espeak-ng)")
	        ->capture_default_str()
	        ->check(CLI::IsMember({ "camera", "speech", "text" }));
	cmd->add_option("--codebook", args->codebook,
	                "With --drive speech or text: the speaker's codebook (built with "
	                "--model)");
	cmd->add_option("--acoustic-model", args->acousticModel,
	                "With --drive speech: the recogniser's pocketsphinx acoustic model, "
	                "adapted to the speaker by adapt-recogniser (default: Debian's en-us, "
	                "for anyone)");
	cmd->add_option("--lag", args->lagMs,
	                "With --drive speech: how far the avatar runs behind the sound, ms (the "
	                "look-ahead; docs/speech.md). With --drive text: how long before a "
	                "line sounds its phones are planned, the silence before each line "
	                "(default 300)")
	        ->capture_default_str()
	        ->check(CLI::Range(0.0, 5000.0));
	cmd->add_option("--text", args->text,
	                "With --drive text: where the lines come from, - (stdin), a file, a "
	                "named pipe or a listening Unix socket (connected to); the run ends "
	                "when it does")
	        ->capture_default_str();
	cmd->add_option("--voice", args->voice,
	                "With --drive text: espeak-ng's voice (en-us, en-gb, en-us+shelby...)")
	        ->capture_default_str();
	cmd->add_option("--audio", args->audio,
	                "Sound: alsa:PCM?..., take:CORPUS/ID, file:WAV, none; auto: the take's "
	                "own sound when --video is a take, else none")
	        ->capture_default_str();
	cmd->add_option("--out", args->out, "MP4 of the output with the captured sound, in sync");
	cmd->add_option("--frames", args->frames, "Folder for every output frame as PNG");
	cmd->add_option("--json", args->json,
	                "One JSON line per frame (pose, b_s, b_a, landmarks, blendshapes, "
	                "confidence) to - (stdout), a listening Unix socket, a named pipe, or a "
	                "file (an existing one, or a new one named .jsonl, .ndjson or .json)");
	cmd->add_option("--vmc", args->vmc,
	                "HOST:PORT of a VMC receiver (OSC over UDP; VSeeFace listens on 39539)");
	cmd->add_option(
	           "--layout", args->layout,
	           "avatar, or side-by-side (the camera with the fitted mesh, then the avatar)")
	        ->capture_default_str()
	        ->check(CLI::IsMember({ "avatar", "side-by-side" }));
	cmd->add_flag("--preview", args->preview,
	              "Show the output in a window on the desktop (X11: DISPLAY; closing it, q "
	              "or Escape stops)");
	cmd->add_option("--play", args->play,
	                "Play the sound on a sound card as it goes out: alsa:PCM[?latency_ms=] "
	                "(alsa:default; the text drive's voice, or the captured sound)");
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
	cmd->add_flag("--predictor-restart", args->live.tracker.predictorRestart,
	              "Restart a lost fit from dlib's landmark predictor too (a model trained "
	              "with --predictor-mapping; loaded while the first frames are tracked)");
	cmd->add_option("--record", args->record,
	                "Record takes into this corpus while the avatar runs (made if missing): "
	                "each take kept is aligned, its live tracking stored, and (--extend) "
	                "added to the codebook");
	cmd->add_option("--prompts", args->prompts,
	                "With --record: prompts, one a line, TEXT or ID<TAB>TEXT (default: the "
	                "project's phonetically rich sentences)");
	cmd->add_option("--extend", args->extend,
	                "With --record: the codebook each take is added to (made if missing), "
	                "saved after every take");
	cmd->add_option("--take-seconds", args->takeSeconds,
	                "With --record: takes of this length, one after another")
	        ->check(CLI::Range(0.04, 600.0));
	cmd->add_flag("--auto", args->autoTakes,
	              "With --record: a take starts when speech begins and ends after 0.7 s of "
	              "silence");
	addAvatarOptions(*cmd, args->avatar);
	cmd->add_flag("-q,--quiet", args->quiet, "No status on stderr");
	cmd->callback([args, cmd, &exitCode] {
		const bool speech = args->drive == "speech", text = args->drive == "text";
		auto usage = [&](const std::string &what) {
			exitCode = fail("live: " + what, kExitUsage);
		};
		if (!speech && !text && args->video.empty())
			return usage(
			        "--video is needed (or --drive speech with --audio, or --drive "
			        "text)");
		if ((speech || text) && !args->video.empty())
			return usage("--drive " + args->drive + " takes no --video: the " +
			             (speech ? "sound" : "text") + " drives the avatar");
		if ((speech || text) && args->codebook.empty())
			return usage("--drive " + args->drive + " needs the speaker's --codebook");
		if ((speech || text) && !args->record.empty())
			return usage("--record needs the camera drive");
		if (text && cmd->count("--audio") > 0)
			return usage("--drive text takes no --audio: the voice is the sound");
		for (const char *o : { "--codebook", "--lag" })
			if (cmd->count(o) > 0 && !speech && !text)
				return usage(std::string(o) + " goes with --drive speech or text");
		for (const char *o : { "--text", "--voice" })
			if (cmd->count(o) > 0 && !text)
				return usage(std::string(o) + " goes with --drive text");
		if (cmd->count("--acoustic-model") > 0 && !speech)
			return usage("--acoustic-model goes with --drive speech");
		// The text drive's look-ahead is also its lead: a line's phones are
		// planned that long before it sounds. 300 ms puts the frames within
		// 3e-5 of the offline synthesis while a line's phones sound
		// (text_driver_test, on the synthetic talker's codebook).
		if (text && cmd->count("--lag") == 0)
			args->lagMs = 300;
		for (const char *o : { "--prompts", "--extend", "--take-seconds", "--auto" })
			if (cmd->count(o) > 0 && args->record.empty()) {
				exitCode = fail(std::string("live: ") + o + " goes with --record",
				                kExitUsage);
				return;
			}
		exitCode = runLive(*args);
	});
}

} // namespace th::cli
