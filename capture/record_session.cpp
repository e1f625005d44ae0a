#include "capture/record_session.h"

#include <cstdio>

namespace th {

SessionCommand sessionCommandOfKey(char c)
{
	switch (c) {
	case ' ':
	case '\n':
	case '\r':
		return SessionCommand::StartStop;
	case 'r':
		return SessionCommand::Redo;
	case 's':
		return SessionCommand::Skip;
	case 'q':
		return SessionCommand::Quit;
	default:
		return SessionCommand::None;
	}
}

SessionCommand sessionCommandOfLine(const std::string &line)
{
	if (line == "start")
		return SessionCommand::Start;
	if (line == "stop")
		return SessionCommand::Stop;
	if (line == "redo")
		return SessionCommand::Redo;
	if (line == "skip")
		return SessionCommand::Skip;
	if (line == "quit")
		return SessionCommand::Quit;
	return line.size() == 1 ? sessionCommandOfKey(line[0]) : SessionCommand::None;
}

RecordSession::RecordSession(TakeRecorder &recorder, const Corpus &corpus,
                             std::vector<Prompt> prompts, const SessionOptions &options)
        : recorder_(recorder), corpus_(corpus), prompts_(std::move(prompts)), options_(options)
{
	for (size_t i = 0; i < prompts_.size(); i++)
		if (prompts_[i].id.empty()) {
			char id[32];
			std::snprintf(id, sizeof id, "take%04zu", i + 1);
			prompts_[i].id = id;
		}
	while (next_ < prompts_.size() && recorded(prompts_[next_]))
		next_++;
	resumedAt_ = next_;
}

bool RecordSession::recorded(const Prompt &p) const
{
	std::error_code ec;
	return fs::exists(corpus_.takeDir(p.id), ec) ||
	       fs::exists(corpus_.partialTakeDir(p.id), ec);
}

void RecordSession::emit(SessionEvent::Kind kind, const std::string &text)
{
	SessionEvent e{ kind, next_, next_ < prompts_.size() ? prompts_[next_].id : "", text, {} };
	events_.push_back(std::move(e));
}

std::vector<SessionEvent> RecordSession::events()
{
	std::vector<SessionEvent> out(std::make_move_iterator(events_.begin()),
	                              std::make_move_iterator(events_.end()));
	events_.clear();
	return out;
}

void RecordSession::announce()
{
	if (next_ < prompts_.size())
		emit(SessionEvent::Kind::Prompt, prompts_[next_].text);
}

bool RecordSession::finished() const
{
	return (options_.count > 0 && kept_ >= options_.count) ||
	       (next_ >= prompts_.size() && !takeOpen_);
}

void RecordSession::advance()
{
	next_++;
	while (next_ < prompts_.size() && recorded(prompts_[next_]))
		next_++;
	announce();
}

void RecordSession::report(const TakeResult &r)
{
	takeOpen_ = false;
	SessionEvent e{ SessionEvent::Kind::Kept, next_, r.id, {}, r };
	if (r.committed) {
		kept_++;
		seconds_ += r.seconds;
		events_.push_back(std::move(e));
		advance();
	} else if (r.error != "discarded") {
		failed_++;
		e.kind = SessionEvent::Kind::NotKept;
		e.text = r.error;
		events_.push_back(std::move(e));
	}
}

void RecordSession::begin(int64_t startAtNs)
{
	if (takeOpen_ || next_ >= prompts_.size() ||
	    (options_.count > 0 && kept_ >= options_.count))
		return;
	TakeInfo info;
	info.id = prompts_[next_].id;
	info.transcript = prompts_[next_].text;
	info.source = options_.source;
	if (Status s = recorder_.beginTake(info, options_.maxFrames, startAtNs); !s) {
		emit(SessionEvent::Kind::Error, s.error().message());
		quit_ = true;
		return;
	}
	takeOpen_ = true;
}

void RecordSession::end()
{
	if (!takeOpen_)
		return;
	Result<TakeResult> r = recorder_.endTake();
	if (r)
		report(*r);
	else
		takeOpen_ = false;
}

// Drops the take in progress; false when it had already ended by itself (its
// set length, the source's end): then it is kept and reported.
bool RecordSession::discard()
{
	if (recorder_.discardTake()) {
		takeOpen_ = false;
		return true;
	}
	if (std::optional<TakeResult> r = recorder_.takeEnded())
		report(*r);
	takeOpen_ = false;
	return false;
}

void RecordSession::handle(SessionCommand command)
{
	switch (command) {
	case SessionCommand::None:
		break;
	case SessionCommand::StartStop:
		if (takeOpen_)
			end();
		else
			begin();
		break;
	case SessionCommand::Start:
		begin();
		break;
	case SessionCommand::Stop:
		end();
		break;
	case SessionCommand::Redo:
		if (takeOpen_) {
			if (!discard())
				break;
			emit(SessionEvent::Kind::Discarded);
			begin();
		}
		break;
	case SessionCommand::Skip:
		if (takeOpen_ && !discard())
			break;
		if (next_ < prompts_.size()) {
			emit(SessionEvent::Kind::Skipped);
			advance();
		}
		break;
	case SessionCommand::Quit:
		quit_ = true;
		break;
	}
}

void RecordSession::poll(const RecorderStats &stats)
{
	if (std::optional<TakeResult> r = recorder_.takeEnded())
		report(*r);
	if (options_.maxFrames > 0 && !takeOpen_ && !stats.videoEnded)
		begin();
	if (options_.autoTakes && !stats.videoEnded) {
		// A take starts with speech (a little before it) and ends once the
		// speech has been followed by trailing silence.
		if (!takeOpen_ && stats.speaking && stats.speechStartNs > lastSpeechNs_) {
			lastSpeechNs_ = stats.speechStartNs;
			begin(stats.speechStartNs - options_.preRollNs);
		} else if (takeOpen_ && !stats.speaking && stats.silenceStartNs > lastSpeechNs_) {
			end();
		}
	}
}

void RecordSession::close()
{
	if (takeOpen_)
		end();
	if (std::optional<TakeResult> r = recorder_.takeEnded())
		report(*r);
}

} // namespace th
