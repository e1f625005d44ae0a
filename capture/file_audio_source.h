#pragma once

// Audio from a WAV file, in blocks timestamped on a clock that starts at
// `startNs` (0 for a plain file; a take's audio_start_ns for a take).

#include <memory>
#include <vector>

#include "capture/audio_source.h"
#include "platform/wav.h"

namespace th {

class FileAudioSource : public AudioSource
{
public:
	// `uri` is what uri() reports; empty: "file:<path>".
	static Result<std::unique_ptr<FileAudioSource>>
	open(const fs::path &path, int64_t startNs = 0, const std::string &uri = {});

	const AudioFormat &format() const override { return format_; }
	Result<bool> read(AudioBlock &block, size_t maxFrames) override;
	const std::string &uri() const override { return uri_; }

	int64_t totalFrames() const { return reader_->info().frames; }

protected:
	FileAudioSource(std::unique_ptr<WavReader> reader, int64_t startNs, std::string uri);

private:
	std::unique_ptr<WavReader> reader_;
	AudioFormat format_;
	int64_t startNs_;
	std::string uri_;
	int64_t position_ = 0;
};

} // namespace th
