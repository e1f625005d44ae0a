#include "live/live_stats.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "live/json_text.h"
#include "platform/file.h"

namespace th {

LatencyWindow::LatencyWindow(size_t capacity)
        : ring_(std::max<size_t>(capacity, 1)), scratch_(ring_.size())
{}

void LatencyWindow::add(int64_t latencyNs)
{
	ring_[next_] = latencyNs;
	next_ = (next_ + 1) % ring_.size();
	size_ = std::min(size_ + 1, ring_.size());
}

LatencyPercentiles LatencyWindow::percentiles()
{
	LatencyPercentiles p;
	p.samples = static_cast<int64_t>(size_);
	if (size_ == 0)
		return p;
	std::copy_n(ring_.begin(), size_, scratch_.begin());
	const auto end = scratch_.begin() + static_cast<std::ptrdiff_t>(size_);
	std::sort(scratch_.begin(), end);
	// Nearest rank: the smallest value with at least q of the samples at or below it.
	auto rank = [&](double q) {
		const auto k = static_cast<size_t>(std::ceil(q * static_cast<double>(size_)));
		return static_cast<double>(scratch_[std::clamp<size_t>(k, 1, size_) - 1]) * 1e-6;
	};
	p.p50Ms = rank(0.50);
	p.p95Ms = rank(0.95);
	p.p99Ms = rank(0.99);
	p.maxMs = static_cast<double>(scratch_[size_ - 1]) * 1e-6;
	return p;
}

LiveStats::LiveStats(size_t latencyWindow) : window_(latencyWindow)
{}

void LiveStats::frameIn()
{
	std::lock_guard lock(mutex_);
	++counters_.framesIn;
}

void LiveStats::frameOut(int64_t latencyNs, double confidence)
{
	std::lock_guard lock(mutex_);
	++counters_.framesOut;
	counters_.confidence = confidence;
	window_.add(latencyNs);
}

void LiveStats::faceLost()
{
	std::lock_guard lock(mutex_);
	++counters_.lost;
}

void LiveStats::setDropped(uint64_t total)
{
	std::lock_guard lock(mutex_);
	counters_.dropped = total;
}

void LiveStats::sinkError()
{
	std::lock_guard lock(mutex_);
	++counters_.sinkErrors;
}

LiveCounters LiveStats::counters() const
{
	std::lock_guard lock(mutex_);
	return counters_;
}

LatencyPercentiles LiveStats::latency()
{
	std::lock_guard lock(mutex_);
	return window_.percentiles();
}

void LiveStats::statusLine(std::string &out)
{
	LiveCounters c;
	LatencyPercentiles p;
	{
		std::lock_guard lock(mutex_);
		c = counters_;
		p = window_.percentiles();
	}
	char buf[256];
	const int n = std::snprintf(
	        buf, sizeof(buf),
	        "in %llu out %llu drop %llu lost %llu conf %.2f latency p50 %.1f p99 %.1f ms",
	        static_cast<unsigned long long>(c.framesIn),
	        static_cast<unsigned long long>(c.framesOut),
	        static_cast<unsigned long long>(c.dropped), static_cast<unsigned long long>(c.lost),
	        c.confidence, p.p50Ms, p.p99Ms);
	out.assign(buf, static_cast<size_t>(std::clamp(n, 0, static_cast<int>(sizeof(buf)) - 1)));
}

void LiveStats::jsonRecord(int64_t nowNs, std::string &out)
{
	LiveCounters c;
	LatencyPercentiles p;
	{
		std::lock_guard lock(mutex_);
		c = counters_;
		p = window_.percentiles();
	}
	using namespace json_text;
	out.clear();
	out += '{';
	intField(out, "t_ns", nowNs, true);
	auto count = [&](const char *name, uint64_t v) {
		intField(out, name, static_cast<int64_t>(v));
	};
	count("frames_in", c.framesIn);
	count("frames_out", c.framesOut);
	count("dropped", c.dropped);
	count("lost", c.lost);
	count("sink_errors", c.sinkErrors);
	field(out, "confidence", c.confidence);
	out += ',';
	key(out, "latency_ms");
	out += '{';
	field(out, "p50", p.p50Ms, true);
	field(out, "p95", p.p95Ms);
	field(out, "p99", p.p99Ms);
	field(out, "max", p.maxMs);
	intField(out, "samples", p.samples);
	out += "}}";
}

Result<std::unique_ptr<StatsFile>> StatsFile::open(const fs::path &path)
{
	// fopen would block on a FIFO and write through a symbolic link.
	if (Status s = checkOutputFile(path); !s)
		return s.error();
	std::FILE *f = std::fopen(path.c_str(), "w");
	if (!f)
		return Error(ErrorCode::Io,
		             "stats file '" + path.string() + "': " + std::strerror(errno));
	return std::unique_ptr<StatsFile>(new StatsFile(f, path));
}

StatsFile::~StatsFile()
{
	std::fclose(file_);
}

Status StatsFile::append(const std::string &record)
{
	if (std::fwrite(record.data(), 1, record.size(), file_) != record.size() ||
	    std::fputc('\n', file_) == EOF || std::fflush(file_) != 0)
		return Error(ErrorCode::Io,
		             "stats file '" + path_.string() + "': " + std::strerror(errno));
	return Status::success();
}

} // namespace th
