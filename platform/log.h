#pragma once

// Logging with one category per component, after libcamera's: a .cpp file says
// TH_LOG_DEFINE_CATEGORY(Corpus) once and then TH_LOG(Corpus, Info) << "...".
// Levels per category come from TH_LOG_LEVELS ("*:warn,Corpus:debug") or from
// setLogLevel(); messages go to stderr, one line each, written atomically.

#include <atomic>
#include <sstream>
#include <string>

namespace th {

enum class LogLevel { Debug = 0, Info = 1, Warning = 2, Error = 3, Off = 4 };

class LogCategory
{
public:
	explicit LogCategory(const char *name);

	const char *name() const { return name_; }
	bool enabled(LogLevel level) const
	{
		return level >= level_.load(std::memory_order_relaxed);
	}
	void setLevel(LogLevel level) { level_.store(level, std::memory_order_relaxed); }

private:
	const char *name_;
	std::atomic<LogLevel> level_;
};

// Set the level of every category (existing and future) whose name matches
// `pattern` ("*" for all).
void setLogLevel(const std::string &pattern, LogLevel level);

class LogMessage
{
public:
	LogMessage(const LogCategory &category, LogLevel level);
	~LogMessage();
	LogMessage(const LogMessage &) = delete;
	LogMessage &operator=(const LogMessage &) = delete;

	std::ostream &stream() { return stream_; }

private:
	const LogCategory &category_;
	LogLevel level_;
	std::ostringstream stream_;
};

} // namespace th

#define TH_LOG_DECLARE_CATEGORY(name) ::th::LogCategory &thLogCategory##name();
#define TH_LOG_DEFINE_CATEGORY(name)                                                               \
	::th::LogCategory &thLogCategory##name()                                                   \
	{                                                                                          \
		static ::th::LogCategory category(#name);                                          \
		return category;                                                                   \
	}

// A for statement rather than if/else, so that `if (x) TH_LOG(...) << ...;` is
// not a dangling else; the body runs at most once.
#define TH_LOG(category, level)                                                                    \
	for (bool thLogOnce_ = thLogCategory##category().enabled(::th::LogLevel::level);           \
	     thLogOnce_; thLogOnce_ = false)                                                       \
	::th::LogMessage(thLogCategory##category(), ::th::LogLevel::level).stream()
