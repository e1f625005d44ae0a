#pragma once

// The live process's statistics: counters (frames in and out, drops, lost
// faces), the tracking confidence, and the latency from capture to sink over a
// window of recent frames, kept in a fixed ring so that a sample costs no
// allocation. They make the one-line status on stderr and the periodic JSON
// record of `--stats FILE`. Every method is safe to call from any stage's thread.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"

namespace th {

struct LatencyPercentiles {
	int64_t samples = 0; // in the window (0: no figures)
	double p50Ms = 0, p95Ms = 0, p99Ms = 0, maxMs = 0;
};

// The last `capacity` latencies; percentiles by nearest rank.
class LatencyWindow
{
public:
	explicit LatencyWindow(size_t capacity);

	void add(int64_t latencyNs);
	// Sorts a copy in a buffer of its own: no allocation.
	LatencyPercentiles percentiles();
	size_t size() const { return size_; }

private:
	std::vector<int64_t> ring_;
	std::vector<int64_t> scratch_;
	size_t next_ = 0;
	size_t size_ = 0;
};

struct LiveCounters {
	uint64_t framesIn = 0;   // frames the capture stage delivered
	uint64_t framesOut = 0;  // frames that reached the sinks
	uint64_t dropped = 0;    // frames a newest-wins queue dropped
	uint64_t lost = 0;       // frames with no face found
	uint64_t sinkErrors = 0; // sends a sink could not make
	double confidence = 0;   // the last frame's tracking confidence, 0..1
};

class LiveStats
{
public:
	explicit LiveStats(size_t latencyWindow = 512);

	void frameIn();
	// A frame reached the sinks, `latencyNs` after its capture.
	void frameOut(int64_t latencyNs, double confidence);
	void faceLost();
	// Drops are counted by the queues; this records their total.
	void setDropped(uint64_t total);
	void sinkError();

	LiveCounters counters() const;
	LatencyPercentiles latency();

	// "in 1250 out 1248 drop 2 lost 0 conf 0.93 latency p50 21.4 p99 38.0 ms",
	// written into `out` (its capacity reused).
	void statusLine(std::string &out);
	// One JSON object, no newline: {"t_ns":..., "frames_in":..., ..., "latency_ms":
	// {"p50":...,"p95":...,"p99":...,"max":...,"samples":...}}.
	void jsonRecord(int64_t nowNs, std::string &out);

private:
	mutable std::mutex mutex_;
	LiveCounters counters_;
	LatencyWindow window_;
};

// The `--stats FILE` output: one JSON record a line, flushed as written.
class StatsFile
{
public:
	static Result<std::unique_ptr<StatsFile>> open(const fs::path &path);
	~StatsFile();
	StatsFile(const StatsFile &) = delete;
	StatsFile &operator=(const StatsFile &) = delete;

	Status append(const std::string &record);

private:
	StatsFile(std::FILE *file, fs::path path) : file_(file), path_(std::move(path)) {}

	std::FILE *file_;
	fs::path path_;
};

} // namespace th
