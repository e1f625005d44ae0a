#include "app/recording.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <unistd.h>

#include "app/cli.h"
#include "fixtures/sentences/sentences.h"

namespace th::cli {

Result<std::vector<Prompt>> recordingPrompts(const std::string &file)
{
	if (!file.empty())
		return readPromptList(file);
	std::vector<Prompt> prompts;
	for (const std::string &s : fixtureSentences())
		prompts.push_back(Prompt{ "", s, 0 });
	return prompts;
}

Result<Corpus> openRecordingCorpus(const std::string &dir, const FrameFormat &video,
                                   const AudioSource *audio, const std::string &speaker,
                                   const char *command)
{
	std::error_code ec;
	if (fs::exists(fs::path(dir) / "corpus.json", ec)) {
		Result<Corpus> corpus = Corpus::open(dir);
		if (!corpus)
			return corpus;
		const RepairOutcome repaired = repairCorpusTakes(*corpus);
		if (repaired.failed > 0)
			std::fprintf(stderr,
			             "%s: %zu interrupted take(s) could not be repaired; their "
			             "data stays (see above)\n",
			             command, repaired.failed);
		return corpus;
	}
	CorpusInfo info;
	info.width = video.width;
	info.height = video.height;
	info.fps = video.fps;
	info.audioRate = audio ? audio->format().sampleRate : 0;
	info.audioChannels = audio ? audio->format().channels : 1;
	info.speaker = speaker;
	return Corpus::create(dir, info);
}

RawTerminal::RawTerminal(int fd) : fd_(fd)
{
	if (tcgetattr(fd_, &saved_) != 0)
		return;
	termios raw = saved_;
	raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
	raw.c_cc[VMIN] = 0;
	raw.c_cc[VTIME] = 0;
	active_ = tcsetattr(fd_, TCSANOW, &raw) == 0;
}

RawTerminal::~RawTerminal()
{
	if (active_)
		tcsetattr(fd_, TCSANOW, &saved_);
}

CommandInput::CommandInput(bool keys) : keys_(keys)
{
	if (keys_)
		raw_ = std::make_unique<RawTerminal>(STDIN_FILENO);
}

std::vector<SessionCommand> CommandInput::read()
{
	std::vector<SessionCommand> out;
	char buf[256];
	const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
	if (n <= 0) {
		open_ = false;
		if (!keys_ && !line_.empty())
			out.push_back(sessionCommandOfLine(line_));
		line_.clear();
		return out;
	}
	for (ssize_t i = 0; i < n; i++) {
		if (keys_) {
			out.push_back(sessionCommandOfKey(buf[i]));
		} else if (buf[i] == '\n') {
			out.push_back(sessionCommandOfLine(line_));
			line_.clear();
		} else if (line_.size() < 64) {
			line_ += buf[i];
		}
	}
	return out;
}

namespace {

// "[#######.....]" for a peak level in dBFS, from -60 to 0, 5 dB a mark.
std::string levelMeter(double db)
{
	constexpr int kWidth = 12;
	const int n = static_cast<int>(std::lround((std::clamp(db, -60.0, 0.0) + 60.0) / 5.0));
	return "[" + std::string(static_cast<size_t>(n), '#') +
	       std::string(static_cast<size_t>(kWidth - n), '.') + "]";
}

} // namespace

std::string recorderStatusText(const RecorderStats &s, bool audio)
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

void printSessionEvents(const std::vector<SessionEvent> &events, const RecordSession &session,
                        const char *command, bool keys)
{
	const char *clear = keys ? "\r\033[K" : "";
	const size_t total = session.prompts().size();
	for (const SessionEvent &e : events) {
		switch (e.kind) {
		case SessionEvent::Kind::Prompt:
			std::fprintf(stderr, "%s%s: prompt %zu/%zu (%s): \"%s\"\n", clear, command,
			             e.prompt + 1, total, e.id.c_str(), e.text.c_str());
			if (keys)
				std::fprintf(stderr,
				             "  space: start/stop  r: redo  s: skip  q: quit\n");
			break;
		case SessionEvent::Kind::Kept:
			std::fprintf(stderr,
			             "%s%s: take %s: %lld frames, %.2f s, %llu dropped%s%s\n",
			             clear, command, e.take.id.c_str(),
			             static_cast<long long>(e.take.frames), e.take.seconds,
			             static_cast<unsigned long long>(e.take.dropped),
			             e.take.error.empty() ? "" : "; ", e.take.error.c_str());
			break;
		case SessionEvent::Kind::NotKept:
			std::fprintf(stderr, "%s%s: take %s not kept: %s\n", clear, command,
			             e.take.id.c_str(), e.text.c_str());
			break;
		case SessionEvent::Kind::Discarded:
			std::fprintf(stderr, "%s%s: take %s discarded; again\n", clear, command,
			             e.id.c_str());
			break;
		case SessionEvent::Kind::Skipped:
			std::fprintf(stderr, "%s%s: prompt %s skipped\n", clear, command,
			             e.id.c_str());
			break;
		case SessionEvent::Kind::Error:
			std::fprintf(stderr, "%s: %s\n", command, e.text.c_str());
			break;
		}
	}
}

} // namespace th::cli
