#pragma once

// The JSON lines sink (`--json -|SOCKET|FIFO|FILE.jsonl`): one JSON object per
// frame, one line each, for other programs and for files: timestamps, pose,
// b_s, b_a, landmarks, blendshapes and the tracking confidence. The line is
// built in a string reserved when the sink opens, so a frame allocates nothing
// once the first has set its size. A write never waits long for a reader: a
// line the reader has no room for within 200 ms is dropped and counted, so the
// stream stays whole lines; a reader that went away, or stopped in the middle
// of a line, is an error (a socket is written with MSG_NOSIGNAL; standard
// output and a named pipe need SIGPIPE ignored, as the command line does).

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "live/blendshapes.h"
#include "platform/error.h"

namespace th {

struct JsonFrame {
	int64_t sequence = 0;
	int64_t captureNs = 0; // the capture timestamp (monotonic clock)
	int64_t sinkNs = 0;    // when the sink received the frame (monotonic clock)
	// The pose: scale (pixels per model unit), angle (radians, image y down),
	// translation (pixels).
	double scale = 1, angle = 0, tx = 0, ty = 0;
	std::span<const double> bs;
	std::span<const double> ba;
	std::span<const double> landmarks; // x0, y0, ... image pixels
	BlendshapeWeights blendshapes;
	double confidence = 0;
	// Whether the tracker found the face in this frame, and the easing's
	// weight w (live/face_easing.h): b_s, b_a and the blendshapes are neutral +
	// smoothstep(w) (face - neutral), the face being the live one while found
	// and the last found one while lost. 1 for the live face; it falls to 0
	// over 0.5 s after a loss, and rises over 0.25 s when the face is found
	// (on a run's first frames too). A program that records the lines keeps
	// those with found true and live_weight 1 to have the tracked face alone.
	bool found = false;
	double liveWeight = 1;
};

class JsonLinesSink
{
public:
	// "-" for standard output; otherwise by what the path is: a listening Unix
	// stream socket (socat UNIX-LISTEN:PATH - reads one) is connected to, a
	// named pipe is opened for a reader that has it open, and a regular file, or
	// a new path named .jsonl, .ndjson or .json, is written as a journal: each
	// line reaches the kernel as it is written, so a killed run keeps every line
	// (finish() syncs it). NotFound when nothing listens on the socket or reads
	// the pipe, or for a path that does not exist under another name (a socket
	// whose listener has not started yet must not become a file);
	// InvalidArgument for a folder, a device or a symbolic link to a file.
	static Result<std::unique_ptr<JsonLinesSink>> open(const std::string &target);
	// Writes to a descriptor the caller keeps open (a pipe, a file, a
	// terminal); `name` names it in messages.
	static std::unique_ptr<JsonLinesSink> onDescriptor(int fd, std::string name);
	~JsonLinesSink();
	JsonLinesSink(const JsonLinesSink &) = delete;
	JsonLinesSink &operator=(const JsonLinesSink &) = delete;

	// The frame's line, newline included (valid until the next call).
	const std::string &format(const JsonFrame &frame);
	// Formats and writes the whole line, or drops it (counted in dropped())
	// when the reader takes nothing for 200 ms. Io (naming the target) when the
	// reader has gone or the write fails; after a line was cut short, every
	// later write fails too.
	Status write(const JsonFrame &frame);

	// For a file: sync and close it, reporting what the last writes could not
	// say (a full disk). Nothing for the others.
	Status finish();
	// The target is a file (not a reader that may drop lines).
	bool isFile() const { return kind_ == Kind::File; }

	uint64_t written() const { return written_; }
	uint64_t dropped() const { return dropped_; }
	uint64_t failed() const { return failed_; }
	const std::string &target() const { return target_; }

private:
	enum class Kind { Descriptor, Socket, Pipe, File };
	// Owns `fd` unless it is a Descriptor's.
	JsonLinesSink(int fd, Kind kind, std::string target);
	static Result<std::unique_ptr<JsonLinesSink>> connectSocket(const std::string &target);
	int waitWritable(int ms) const;

	int fd_;
	Kind kind_;
	std::string target_;
	std::string line_;
	uint64_t written_ = 0;
	uint64_t dropped_ = 0;
	uint64_t failed_ = 0;
	bool broken_ = false;
	std::string brokenReason_;
};

} // namespace th
