#pragma once

// What `record` and `live --record` share: the prompts, the corpus (made from
// the sources' formats, or opened with its interrupted takes repaired), the
// speaker's commands from the terminal or stdin, and how the session and the
// recorder are shown.

#include <memory>
#include <string>
#include <vector>

#include <termios.h>

#include "capture/audio_source.h"
#include "capture/corpus.h"
#include "capture/frame_source.h"
#include "capture/record_session.h"
#include "capture/take_list.h"
#include "capture/take_recorder.h"
#include "platform/error.h"

namespace th::cli {

// --prompts FILE (TEXT or ID<TAB>TEXT a line), or else the project's 400
// phonetically rich sentences.
Result<std::vector<Prompt>> recordingPrompts(const std::string &file);

// The corpus at `dir`: opened, its partial takes repaired (reported on
// stderr), or made from the sources' formats.
Result<Corpus> openRecordingCorpus(const std::string &dir, const FrameFormat &video,
                                   const AudioSource *audio, const std::string &speaker,
                                   const char *command);

// The terminal in "one key at a time" mode for as long as this lives; Ctrl-C
// still raises SIGINT.
class RawTerminal
{
public:
	explicit RawTerminal(int fd);
	~RawTerminal();
	RawTerminal(const RawTerminal &) = delete;
	RawTerminal &operator=(const RawTerminal &) = delete;

private:
	int fd_;
	termios saved_{};
	bool active_ = false;
};

// The speaker's commands on stdin: keys on a terminal (raw mode while this
// lives), lines otherwise.
class CommandInput
{
public:
	explicit CommandInput(bool keys);
	// Whether stdin is still worth polling.
	bool open() const { return open_; }
	// After poll() saw stdin readable: the commands it held. At the end of
	// stdin, a last line without its newline still counts, and open() is false.
	std::vector<SessionCommand> read();

private:
	bool keys_;
	bool open_ = true;
	std::string line_;
	std::unique_ptr<RawTerminal> raw_;
};

// "25.0 fps 0 drop 0 bad | mic [#######.....] -22 dB | recording take0001 0.40 s":
// under 80 columns, for a terminal over ssh.
std::string recorderStatusText(const RecorderStats &stats, bool audio);

// Prints the session's events on stderr, prefixed by "`command`: ". `keys`:
// the terminal interface (lines are cleared first; the keys are shown).
void printSessionEvents(const std::vector<SessionEvent> &events, const RecordSession &session,
                        const char *command, bool keys);
inline void printSessionEvents(RecordSession &session, const char *command, bool keys)
{
	printSessionEvents(session.events(), session, command, keys);
}

} // namespace th::cli
