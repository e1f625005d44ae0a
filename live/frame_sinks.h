#pragma once

// The live sinks that adapt an existing writer to the pipeline:
//   FramesSink  `--frames DIR`    one PNG per frame
//   JsonSink    `--json -|PATH`   one JSON line per frame to stdout, a socket, a
//                                 named pipe or a file (live/json_lines_sink.h)
//   VmcSink     `--vmc HOST:PORT` one VMC bundle per frame (live/vmc_sender.h)
//   V4l2OutSink `--v4l2-out DEV`  a virtual webcam (live/v4l2_output.h)

#include <cstdint>
#include <memory>
#include <string>

#include "live/json_lines_sink.h"
#include "live/live_sink.h"
#include "live/v4l2_output.h"
#include "live/vmc_sender.h"
#include "platform/file.h"
#include "render/frame_sink.h"

namespace th {

class FramesSink : public LiveSink
{
public:
	// Creates `dir` when missing; an existing file there is an error.
	static Result<std::unique_ptr<FramesSink>> open(const fs::path &dir);

	const std::string &name() const override { return name_; }
	// frame_NNNNNN.png (render/frame_sink.h), numbered in the order written.
	Status consume(const OutputFrame &frame) override;

private:
	FramesSink(std::unique_ptr<PngSequenceWriter> pngs, const fs::path &dir)
	        : pngs_(std::move(pngs)), name_("--frames " + dir.string())
	{}

	std::unique_ptr<PngSequenceWriter> pngs_;
	std::string name_;
};

class JsonSink : public LiveSink
{
public:
	explicit JsonSink(std::unique_ptr<JsonLinesSink> out)
	        : out_(std::move(out)), name_("--json " + out_->target())
	{}

	const std::string &name() const override { return name_; }
	Status consume(const OutputFrame &frame) override;
	// A file is synced and closed.
	Status finish() override { return out_->finish(); }
	// Lines dropped while the reader took nothing: a passing fault.
	uint64_t faults() const override { return out_->dropped(); }

private:
	std::unique_ptr<JsonLinesSink> out_;
	std::string name_;
};

class VmcSink : public LiveSink
{
public:
	explicit VmcSink(std::unique_ptr<VmcSender> sender)
	        : sender_(std::move(sender)), name_("--vmc " + sender_->destination())
	{}

	const std::string &name() const override { return name_; }
	// A receiver that is not listening (yet) is a passing fault: UDP has no
	// connection to lose, and a marionette started later should get frames.
	Status consume(const OutputFrame &frame) override;
	uint64_t faults() const override { return sender_->failed(); }

private:
	std::unique_ptr<VmcSender> sender_;
	std::string name_;
};

class V4l2OutSink : public LiveSink
{
public:
	explicit V4l2OutSink(std::unique_ptr<V4l2Output> out)
	        : out_(std::move(out)), name_("--v4l2-out " + out_->path())
	{}

	const std::string &name() const override { return name_; }
	// A frame the device had no room for (no reader yet) is skipped and
	// counted as a passing fault; a lost device stops the sink.
	Status consume(const OutputFrame &frame) override { return out_->write(frame.image); }
	uint64_t faults() const override { return out_->skipped(); }

private:
	std::unique_ptr<V4l2Output> out_;
	std::string name_;
};

} // namespace th
