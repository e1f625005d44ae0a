#pragma once

// A recording session over a TakeRecorder: the prompts, which one comes next
// (after the ones already in the corpus, so a session resumes), and what the
// speaker asks for: start, stop, redo, skip; takes of a set length that follow
// one another; takes started by speech and ended by the silence after it.
// `record` and `live --record` drive one from keys, stdin lines or by itself;
// what happens comes back as events, for the command to show.

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "capture/corpus.h"
#include "capture/take_list.h"
#include "capture/take_recorder.h"

namespace th {

enum class SessionCommand { None, StartStop, Start, Stop, Redo, Skip, Quit };

// A key of the terminal interface (space or Enter: start/stop, r, s, q).
SessionCommand sessionCommandOfKey(char c);
// A line of stdin: start, stop, redo, skip, quit, or one of the keys.
SessionCommand sessionCommandOfLine(const std::string &line);

struct SessionOptions {
	int64_t maxFrames = 0;  // > 0: takes of this many frames, one after another
	int count = 0;          // > 0: stop after this many takes
	bool autoTakes = false; // a take starts with speech and ends after its silence
	int64_t preRollNs = 0;  // with autoTakes: a take starts this long before the speech
	std::string source;     // the video URI, for take.json
};

struct SessionEvent {
	enum class Kind {
		Prompt,    // the prompt to read next
		Kept,      // a take was committed (take)
		NotKept,   // a take failed (take.error)
		Discarded, // redo: the take in progress was dropped
		Skipped,   // the prompt was skipped
		Error,     // a take could not begin (message): the session ends
	} kind;
	size_t prompt = 0; // its position in the prompts
	std::string id;
	std::string text; // the prompt, or the error
	TakeResult take;  // Kept and NotKept
};

class RecordSession
{
public:
	// Borrows `recorder` and `corpus`. Prompts without an id are numbered
	// take0001, take0002... by their position.
	RecordSession(TakeRecorder &recorder, const Corpus &corpus, std::vector<Prompt> prompts,
	              const SessionOptions &options);

	// Prompts already recorded when the session began (resumed after them).
	size_t resumedAt() const { return resumedAt_; }
	const std::vector<Prompt> &prompts() const { return prompts_; }
	// The prompt to read next; prompts().size() once every one is done.
	size_t next() const { return next_; }

	// The first Prompt event (call once, when the speaker is ready).
	void announce();
	void handle(SessionCommand command);
	// Each tick: a take that ended by itself, the next take of a set length,
	// and the takes speech starts and ends.
	void poll(const RecorderStats &stats);
	// Ends the take in progress (kept) and takes any last result.
	void close();

	bool takeOpen() const { return takeOpen_; }
	// Every prompt is recorded, or the takes asked for.
	bool finished() const;
	bool quitRequested() const { return quit_; }
	int takesKept() const { return kept_; }
	double secondsKept() const { return seconds_; }
	int takesFailed() const { return failed_; }

	// The events since the last call, oldest first.
	std::vector<SessionEvent> events();

private:
	bool recorded(const Prompt &p) const;
	void advance();
	void report(const TakeResult &r);
	void begin(int64_t startAtNs = -1);
	void end();
	bool discard();
	void emit(SessionEvent::Kind kind, const std::string &text = {});

	TakeRecorder &recorder_;
	const Corpus &corpus_;
	std::vector<Prompt> prompts_;
	SessionOptions options_;
	size_t next_ = 0;
	size_t resumedAt_ = 0;
	bool takeOpen_ = false;
	bool quit_ = false;
	int kept_ = 0;
	int failed_ = 0;
	double seconds_ = 0;
	int64_t lastSpeechNs_ = 0; // the speech that started the last automatic take
	std::deque<SessionEvent> events_;
};

} // namespace th
