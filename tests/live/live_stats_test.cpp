#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "live/live_stats.h"
#include "temp_dir.h"

namespace th {
namespace {

constexpr int64_t kMs = 1'000'000;

TEST(LatencyWindow, PercentilesByNearestRank)
{
	LatencyWindow w(100);
	EXPECT_EQ(w.percentiles().samples, 0);
	// 1..100 ms, in a scrambled order.
	for (int i = 0; i < 100; ++i)
		w.add(((i * 37) % 100 + 1) * kMs);
	const LatencyPercentiles p = w.percentiles();
	EXPECT_EQ(p.samples, 100);
	EXPECT_DOUBLE_EQ(p.p50Ms, 50.0);
	EXPECT_DOUBLE_EQ(p.p95Ms, 95.0);
	EXPECT_DOUBLE_EQ(p.p99Ms, 99.0);
	EXPECT_DOUBLE_EQ(p.maxMs, 100.0);
}

TEST(LatencyWindow, KeepsOnlyTheLatestSamples)
{
	LatencyWindow w(10);
	for (int i = 1; i <= 25; ++i)
		w.add(i * kMs);
	const LatencyPercentiles p = w.percentiles();
	EXPECT_EQ(p.samples, 10);
	EXPECT_DOUBLE_EQ(p.p50Ms, 20.0); // of 16..25
	EXPECT_DOUBLE_EQ(p.maxMs, 25.0);
	EXPECT_DOUBLE_EQ(p.p99Ms, 25.0);
}

TEST(LiveStats, StatusLineAndJsonRecord)
{
	LiveStats s(64);
	for (int i = 0; i < 5; ++i)
		s.frameIn();
	s.frameOut(20 * kMs, 0.9);
	s.frameOut(30 * kMs, 0.8);
	s.setDropped(3);
	s.faceLost();
	s.sinkError();
	std::string line;
	s.statusLine(line);
	EXPECT_EQ(line, "in 5 out 2 drop 3 lost 1 conf 0.80 latency p50 20.0 p99 30.0 ms");

	std::string record;
	s.jsonRecord(123456789, record);
	const nlohmann::json j = nlohmann::json::parse(record);
	EXPECT_EQ(j["t_ns"].get<int64_t>(), 123456789);
	EXPECT_EQ(j["frames_in"].get<int>(), 5);
	EXPECT_EQ(j["frames_out"].get<int>(), 2);
	EXPECT_EQ(j["dropped"].get<int>(), 3);
	EXPECT_EQ(j["lost"].get<int>(), 1);
	EXPECT_EQ(j["sink_errors"].get<int>(), 1);
	EXPECT_EQ(j["confidence"].get<double>(), 0.8);
	EXPECT_EQ(j["latency_ms"]["p50"].get<double>(), 20.0);
	EXPECT_EQ(j["latency_ms"]["p95"].get<double>(), 30.0);
	EXPECT_EQ(j["latency_ms"]["max"].get<double>(), 30.0);
	EXPECT_EQ(j["latency_ms"]["samples"].get<int>(), 2);
}

TEST(LiveStats, CountsFromSeveralThreads)
{
	LiveStats s;
	auto work = [&] {
		for (int i = 0; i < 20'000; ++i) {
			s.frameIn();
			s.frameOut(kMs, 1.0);
		}
	};
	std::thread a(work), b(work);
	a.join();
	b.join();
	EXPECT_EQ(s.counters().framesIn, 40'000u);
	EXPECT_EQ(s.counters().framesOut, 40'000u);
	EXPECT_EQ(s.latency().samples, 512);
}

TEST(StatsFile, OneRecordALine)
{
	test::TempDir dir;
	auto file = StatsFile::open(dir / "stats.jsonl");
	ASSERT_TRUE(file.ok()) << file.error().message();
	LiveStats s;
	std::string record;
	for (int64_t t = 1; t <= 3; ++t) {
		s.frameIn();
		s.jsonRecord(t, record);
		ASSERT_TRUE((*file)->append(record).ok());
	}
	std::ifstream in(dir / "stats.jsonl");
	std::string line;
	int64_t t = 0;
	while (std::getline(in, line)) {
		const nlohmann::json j = nlohmann::json::parse(line);
		++t;
		EXPECT_EQ(j["t_ns"].get<int64_t>(), t);
		EXPECT_EQ(j["frames_in"].get<int64_t>(), t);
	}
	EXPECT_EQ(t, 3);

	auto bad = StatsFile::open(dir / "no-such-dir" / "stats.jsonl");
	ASSERT_FALSE(bad.ok());
	EXPECT_NE(bad.error().message().find("no-such-dir"), std::string::npos);
}

} // namespace
} // namespace th
