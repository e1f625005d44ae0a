#include <cmath>
#include <csignal>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "live/json_lines_sink.h"
#include "platform/file.h"
#include "temp_dir.h"

namespace th {
namespace {

// A listening Unix socket, the other program's end.
class Listener
{
public:
	explicit Listener(const std::string &path)
	{
		fd_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
		sockaddr_un a{};
		a.sun_family = AF_UNIX;
		path.copy(a.sun_path, sizeof(a.sun_path) - 1);
		ok_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr *>(&a), sizeof(a)) == 0 &&
		      ::listen(fd_, 1) == 0;
	}
	~Listener()
	{
		if (peer_ >= 0)
			::close(peer_);
		if (fd_ >= 0)
			::close(fd_);
	}
	bool ok() const { return ok_; }
	bool accept()
	{
		peer_ = ::accept(fd_, nullptr, nullptr);
		return peer_ >= 0;
	}
	void hangUp()
	{
		::close(peer_);
		peer_ = -1;
	}
	// Everything the sink wrote, once it has closed its end.
	std::string readAll()
	{
		std::string all;
		char buf[4096];
		ssize_t n;
		while ((n = ::read(peer_, buf, sizeof(buf))) > 0)
			all.append(buf, static_cast<size_t>(n));
		return all;
	}

private:
	int fd_ = -1;
	int peer_ = -1;
	bool ok_ = false;
};

JsonFrame frame(int64_t seq, const std::vector<double> &bs, const std::vector<double> &ba,
                const std::vector<double> &landmarks)
{
	JsonFrame f;
	f.sequence = seq;
	f.captureNs = 1'000'000'000 + seq * 40'000'000;
	f.sinkNs = f.captureNs + 12'345'678;
	f.scale = 61.5;
	f.angle = -0.03;
	f.tx = 180.25;
	f.ty = 144.0;
	f.bs = bs;
	f.ba = ba;
	f.landmarks = landmarks;
	f.blendshapes[Blendshape::JawOpen] = 0.5f;
	f.blendshapes[Blendshape::EyeBlinkRight] = 1.0f;
	f.confidence = 0.875;
	f.found = seq % 2 == 0;
	f.liveWeight = 0.25;
	return f;
}

TEST(JsonLinesSink, EveryFrameIsOneParsableLine)
{
	test::TempDir dir;
	const std::string path = (dir / "th.sock").string();
	Listener listener(path);
	ASSERT_TRUE(listener.ok());
	auto sink = JsonLinesSink::open(path);
	ASSERT_TRUE(sink.ok()) << sink.error().message();
	ASSERT_TRUE(listener.accept());

	const std::vector<double> bs{ 0.5, -1.25, 3.0 };
	const std::vector<double> ba{ 0.1, 0.2 };
	std::vector<double> landmarks(136);
	for (size_t i = 0; i < landmarks.size(); ++i)
		landmarks[i] = 0.5 * static_cast<double>(i);
	for (int64_t seq = 0; seq < 3; ++seq)
		ASSERT_TRUE((*sink)->write(frame(seq, bs, ba, landmarks)).ok());
	EXPECT_EQ((*sink)->written(), 3u);
	sink->reset();

	std::istringstream lines(listener.readAll());
	std::string line;
	int64_t seq = 0;
	while (std::getline(lines, line)) {
		const nlohmann::json j = nlohmann::json::parse(line);
		EXPECT_EQ(j["seq"].get<int64_t>(), seq);
		EXPECT_EQ(j["t_capture_ns"].get<int64_t>(), 1'000'000'000 + seq * 40'000'000);
		EXPECT_EQ(j["t_sink_ns"].get<int64_t>() - j["t_capture_ns"].get<int64_t>(),
		          12'345'678);
		EXPECT_EQ(j["pose"]["scale"].get<double>(), 61.5);
		EXPECT_EQ(j["pose"]["angle"].get<double>(), -0.03);
		EXPECT_EQ(j["pose"]["tx"].get<double>(), 180.25);
		EXPECT_EQ(j["pose"]["ty"].get<double>(), 144.0);
		EXPECT_EQ(j["b_s"].get<std::vector<double>>(), bs);
		EXPECT_EQ(j["b_a"].get<std::vector<double>>(), ba);
		EXPECT_EQ(j["landmarks"].get<std::vector<double>>(), landmarks);
		EXPECT_EQ(j["blendshapes"].size(), size_t(kNumBlendshapes));
		EXPECT_EQ(j["blendshapes"]["jawOpen"].get<double>(), 0.5);
		EXPECT_EQ(j["blendshapes"]["eyeBlinkRight"].get<double>(), 1.0);
		EXPECT_EQ(j["blendshapes"]["mouthPucker"].get<double>(), 0.0);
		EXPECT_EQ(j["confidence"].get<double>(), 0.875);
		EXPECT_EQ(j["found"].get<bool>(), seq % 2 == 0);
		EXPECT_EQ(j["live_weight"].get<double>(), 0.25);
		++seq;
	}
	EXPECT_EQ(seq, 3);
}

TEST(JsonLinesSink, NonFiniteNumbersAreNull)
{
	auto sink = JsonLinesSink::open("-");
	ASSERT_TRUE(sink.ok());
	const std::vector<double> bs{ std::numeric_limits<double>::quiet_NaN(),
		                      std::numeric_limits<double>::infinity() };
	JsonFrame f = frame(7, bs, {}, {});
	const std::string &line = (*sink)->format(f);
	ASSERT_FALSE(line.empty());
	EXPECT_EQ(line.back(), '\n');
	const nlohmann::json j = nlohmann::json::parse(line);
	EXPECT_TRUE(j["b_s"][0].is_null());
	EXPECT_TRUE(j["b_s"][1].is_null());
	EXPECT_TRUE(j["b_a"].empty());
}

// A pipe whose reader takes nothing for now, one page deep.
struct StalledPipe {
	int fds[2] = { -1, -1 };
	StalledPipe()
	{
		if (::pipe2(fds, O_CLOEXEC) == 0)
			::fcntl(fds[1], F_SETPIPE_SZ, 4096);
	}
	~StalledPipe()
	{
		for (int fd : fds)
			if (fd >= 0)
				::close(fd);
	}
	std::string drain()
	{
		std::string all;
		char buf[4096];
		::fcntl(fds[0], F_SETFL, O_NONBLOCK);
		ssize_t n;
		while ((n = ::read(fds[0], buf, sizeof(buf))) > 0)
			all.append(buf, static_cast<size_t>(n));
		return all;
	}
};

// A reader that is not reading costs lines, whole ones, and never holds the
// sink's thread: the stream it reads later is still one object per line.
TEST(JsonLinesSink, AStalledPipeLosesWholeLinesAndNeverBlocks)
{
	StalledPipe pipe;
	ASSERT_GE(pipe.fds[1], 0);
	auto sink = JsonLinesSink::onDescriptor(pipe.fds[1], "pipe");
	const std::vector<double> bs{ 0.5, -1.25, 3.0 };
	for (int i = 0; i < 3; ++i)
		ASSERT_TRUE(sink->write(frame(i, bs, {}, {})).ok());
	EXPECT_GE(sink->dropped(), 1u);
	EXPECT_EQ(sink->written() + sink->dropped(), 3u);
	std::string stream = pipe.drain();
	ASSERT_TRUE(sink->write(frame(3, bs, {}, {})).ok());
	stream += pipe.drain();
	std::istringstream lines(stream);
	std::string line;
	uint64_t parsed = 0;
	int64_t lastSeq = -1;
	while (std::getline(lines, line)) {
		const nlohmann::json j = nlohmann::json::parse(line);
		EXPECT_GT(j["seq"].get<int64_t>(), lastSeq);
		lastSeq = j["seq"].get<int64_t>();
		++parsed;
	}
	EXPECT_EQ(parsed, sink->written());
	EXPECT_EQ(lastSeq, 3);
}

// A line longer than the reader takes is cut short: the stream could not be
// parsed after it, so the sink says so and refuses every later line.
TEST(JsonLinesSink, AReaderStoppedMidLineEndsTheSink)
{
	StalledPipe pipe;
	ASSERT_GE(pipe.fds[1], 0);
	auto sink = JsonLinesSink::onDescriptor(pipe.fds[1], "pipe");
	const std::vector<double> landmarks(1000, 123.456789);
	Status s = sink->write(frame(0, {}, {}, landmarks));
	ASSERT_FALSE(s.ok());
	EXPECT_EQ(s.error().code(), ErrorCode::Io);
	EXPECT_NE(s.error().message().find("middle of a line"), std::string::npos)
	        << s.error().message();
	pipe.drain();
	EXPECT_FALSE(sink->write(frame(1, {}, {}, {})).ok());
	EXPECT_EQ(sink->written(), 0u);
}

TEST(JsonLinesSink, NoListenerAndAGoneReaderAreErrors)
{
	test::TempDir dir;
	auto none = JsonLinesSink::open((dir / "nobody.sock").string());
	ASSERT_FALSE(none.ok());
	EXPECT_EQ(none.error().code(), ErrorCode::NotFound);
	EXPECT_NE(none.error().message().find("nobody.sock"), std::string::npos);
	// A listener that has not started yet must find its path free, not a file.
	EXPECT_FALSE(fs::exists(dir / "nobody.sock"));
	EXPECT_NE(none.error().message().find(".jsonl"), std::string::npos)
	        << none.error().message();
	EXPECT_FALSE(JsonLinesSink::open(std::string(200, 'x')).ok());

	const std::string path = (dir / "th.sock").string();
	Listener listener(path);
	ASSERT_TRUE(listener.ok());
	auto sink = JsonLinesSink::open(path);
	ASSERT_TRUE(sink.ok());
	ASSERT_TRUE(listener.accept());
	listener.hangUp();
	// The first write after the hang-up may still be buffered; a later one fails.
	Status last = Status::success();
	for (int i = 0; i < 10 && last.ok(); ++i)
		last = (*sink)->write(frame(i, {}, {}, {}));
	ASSERT_FALSE(last.ok());
	EXPECT_EQ(last.error().code(), ErrorCode::Io);
	EXPECT_NE(last.error().message().find("th.sock"), std::string::npos);
	EXPECT_NE(last.error().message().find("the reader went away"), std::string::npos)
	        << last.error().message();
	EXPECT_EQ((*sink)->failed(), 1u);
}

std::vector<nlohmann::json> parseLines(const std::string &text)
{
	std::vector<nlohmann::json> out;
	std::istringstream lines(text);
	std::string line;
	while (std::getline(lines, line))
		out.push_back(nlohmann::json::parse(line));
	return out;
}

std::string fileText(const fs::path &path)
{
	std::ifstream in(path);
	std::stringstream ss;
	ss << in.rdbuf();
	return ss.str();
}

// A file is a journal: each line is in it as soon as it is written, so a run
// that is killed keeps every frame it wrote; finish() syncs and closes it.
TEST(JsonLinesSink, AFileHoldsEveryLineAsItIsWritten)
{
	test::TempDir dir;
	const fs::path path = dir / "frames.jsonl";
	auto sink = JsonLinesSink::open(path.string());
	ASSERT_TRUE(sink.ok()) << sink.error().message();
	EXPECT_TRUE((*sink)->isFile());
	const std::vector<double> bs{ 0.5, -1.25 };
	for (int64_t seq = 0; seq < 3; ++seq)
		ASSERT_TRUE((*sink)->write(frame(seq, bs, {}, {})).ok());
	std::vector<nlohmann::json> lines = parseLines(fileText(path));
	ASSERT_EQ(lines.size(), 3u);
	for (int64_t seq = 0; seq < 3; ++seq) {
		EXPECT_EQ(lines[static_cast<size_t>(seq)]["seq"].get<int64_t>(), seq);
		EXPECT_EQ(lines[static_cast<size_t>(seq)]["b_s"].get<std::vector<double>>(), bs);
	}
	EXPECT_TRUE((*sink)->finish().ok());
	EXPECT_FALSE((*sink)->write(frame(3, bs, {}, {})).ok());
	EXPECT_EQ(parseLines(fileText(path)).size(), 3u);
	EXPECT_EQ((*sink)->written(), 3u);
	EXPECT_EQ((*sink)->dropped(), 0u);
}

// An existing regular file is replaced whatever its name; a new path must be
// named as a JSON file, and folders, links and missing folders are refused.
TEST(JsonLinesSink, AFileTargetIsChosenByWhatThePathIs)
{
	test::TempDir dir;
	const fs::path old = dir / "old.txt";
	{
		std::ofstream(old) << "earlier contents\n";
	}
	auto replaced = JsonLinesSink::open(old.string());
	ASSERT_TRUE(replaced.ok()) << replaced.error().message();
	ASSERT_TRUE((*replaced)->write(frame(7, {}, {}, {})).ok());
	ASSERT_TRUE((*replaced)->finish().ok());
	std::vector<nlohmann::json> lines = parseLines(fileText(old));
	ASSERT_EQ(lines.size(), 1u);
	EXPECT_EQ(lines[0]["seq"].get<int64_t>(), 7);

	for (const char *name : { "a.ndjson", "b.json" }) {
		auto s = JsonLinesSink::open((dir / name).string());
		ASSERT_TRUE(s.ok()) << name << ": " << s.error().message();
		EXPECT_TRUE((*s)->isFile());
	}

	auto folder = JsonLinesSink::open(dir.path().string());
	ASSERT_FALSE(folder.ok());
	EXPECT_EQ(folder.error().code(), ErrorCode::InvalidArgument);

	const fs::path link = dir / "link.jsonl";
	fs::create_symlink(old, link);
	auto linked = JsonLinesSink::open(link.string());
	ASSERT_FALSE(linked.ok());
	EXPECT_EQ(linked.error().code(), ErrorCode::InvalidArgument);
	EXPECT_EQ(parseLines(fileText(old)).size(), 1u);

	auto nowhere = JsonLinesSink::open((dir / "no" / "such" / "f.jsonl").string());
	ASSERT_FALSE(nowhere.ok());
	EXPECT_EQ(nowhere.error().code(), ErrorCode::Io);
	EXPECT_NE(nowhere.error().message().find("f.jsonl"), std::string::npos);
}

// A named pipe is written only while a program reads it: opening one that no
// program has open would block, so it is NotFound instead.
TEST(JsonLinesSink, ANamedPipeNeedsAReader)
{
	test::TempDir dir;
	const fs::path fifo = dir / "frames";
	ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
	auto none = JsonLinesSink::open(fifo.string());
	ASSERT_FALSE(none.ok());
	EXPECT_EQ(none.error().code(), ErrorCode::NotFound);
	EXPECT_NE(none.error().message().find("frames"), std::string::npos);

	const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
	ASSERT_GE(reader, 0);
	auto sink = JsonLinesSink::open(fifo.string());
	ASSERT_TRUE(sink.ok()) << sink.error().message();
	EXPECT_FALSE((*sink)->isFile());
	for (int64_t seq = 0; seq < 2; ++seq)
		ASSERT_TRUE((*sink)->write(frame(seq, {}, {}, {})).ok());
	std::string all;
	char buf[4096];
	ssize_t n;
	while ((n = ::read(reader, buf, sizeof(buf))) > 0)
		all.append(buf, static_cast<size_t>(n));
	std::vector<nlohmann::json> lines = parseLines(all);
	ASSERT_EQ(lines.size(), 2u);
	EXPECT_EQ(lines[1]["seq"].get<int64_t>(), 1);

	// The reader leaves: an error that says so (the command line ignores
	// SIGPIPE, as here, so that a write racing the hang-up is an error too).
	const auto previous = std::signal(SIGPIPE, SIG_IGN);
	::close(reader);
	Status gone = (*sink)->write(frame(2, {}, {}, {}));
	std::signal(SIGPIPE, previous);
	ASSERT_FALSE(gone.ok());
	EXPECT_EQ(gone.error().code(), ErrorCode::Io);
	EXPECT_NE(gone.error().message().find("the reader went away"), std::string::npos)
	        << gone.error().message();
}

} // namespace
} // namespace th
