#include "platform/log.h"

#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <vector>

#include "platform/clock.h"

namespace th {

namespace {

struct Rule {
	std::string pattern;
	LogLevel level;
};

struct Registry {
	std::mutex mutex;
	std::vector<LogCategory *> categories;
	std::vector<Rule> rules;
	bool envParsed = false;
};

Registry &registry()
{
	static Registry r;
	return r;
}

bool matches(const std::string &pattern, const char *name)
{
	return pattern == "*" || pattern == name;
}

LogLevel parseLevel(const std::string &s)
{
	if (s == "debug" || s == "0")
		return LogLevel::Debug;
	if (s == "info" || s == "1")
		return LogLevel::Info;
	if (s == "warn" || s == "warning" || s == "2")
		return LogLevel::Warning;
	if (s == "error" || s == "3")
		return LogLevel::Error;
	return LogLevel::Off;
}

// TH_LOG_LEVELS="*:warn,Corpus:debug"; later rules override earlier ones.
void parseEnvLocked(Registry &r)
{
	if (r.envParsed)
		return;
	r.envParsed = true;
	const char *env = std::getenv("TH_LOG_LEVELS");
	if (!env)
		return;
	std::string spec(env);
	size_t pos = 0;
	while (pos <= spec.size()) {
		size_t end = spec.find(',', pos);
		if (end == std::string::npos)
			end = spec.size();
		std::string item = spec.substr(pos, end - pos);
		size_t colon = item.find(':');
		if (colon != std::string::npos)
			r.rules.push_back(
			        { item.substr(0, colon), parseLevel(item.substr(colon + 1)) });
		pos = end + 1;
	}
}

const char *levelName(LogLevel level)
{
	switch (level) {
	case LogLevel::Debug:
		return "DEBUG";
	case LogLevel::Info:
		return "INFO";
	case LogLevel::Warning:
		return "WARN";
	case LogLevel::Error:
		return "ERROR";
	case LogLevel::Off:
		break;
	}
	return "";
}

} // namespace

LogCategory::LogCategory(const char *name) : name_(name), level_(LogLevel::Warning)
{
	Registry &r = registry();
	std::lock_guard lock(r.mutex);
	parseEnvLocked(r);
	for (const Rule &rule : r.rules)
		if (matches(rule.pattern, name_))
			level_ = rule.level;
	r.categories.push_back(this);
}

void setLogLevel(const std::string &pattern, LogLevel level)
{
	Registry &r = registry();
	std::lock_guard lock(r.mutex);
	parseEnvLocked(r);
	r.rules.push_back({ pattern, level });
	for (LogCategory *c : r.categories)
		if (matches(pattern, c->name()))
			c->setLevel(level);
}

LogMessage::LogMessage(const LogCategory &category, LogLevel level)
        : category_(category), level_(level)
{}

LogMessage::~LogMessage()
{
	double t = static_cast<double>(monotonicNs()) * 1e-9;
	std::string line = stream_.str();
	// One fprintf per message so that lines from several threads do not interleave.
	std::fprintf(stderr, "[%.3f] %s %s: %s\n", t, levelName(level_), category_.name(),
	             line.c_str());
}

} // namespace th
