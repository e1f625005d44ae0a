#include "capture/file_audio_source.h"

#include "platform/clock.h"

namespace th {

FileAudioSource::FileAudioSource(std::unique_ptr<WavReader> reader, int64_t startNs,
                                 std::string uri)
        : reader_(std::move(reader)), startNs_(startNs), uri_(std::move(uri))
{
	format_.sampleRate = reader_->info().sampleRate;
	format_.channels = reader_->info().channels;
}

Result<std::unique_ptr<FileAudioSource>>
FileAudioSource::open(const fs::path &path, int64_t startNs, const std::string &uri)
{
	auto reader = WavReader::open(path);
	if (!reader)
		return reader.error();
	return std::unique_ptr<FileAudioSource>(new FileAudioSource(
	        std::move(*reader), startNs, uri.empty() ? "file:" + path.string() : uri));
}

Result<bool> FileAudioSource::read(AudioBlock &block, size_t maxFrames)
{
	if (maxFrames == 0)
		return Error{ ErrorCode::InvalidArgument, uri_ + ": read of 0 frames" };
	const size_t channels = static_cast<size_t>(format_.channels);
	block.samples.resize(maxFrames * channels);
	Result<size_t> n = reader_->read(block.samples);
	if (!n)
		return n.error();
	block.samples.resize(*n * channels);
	if (*n == 0)
		return false;
	block.firstFrame = position_;
	// Each block's time from its absolute sample index: no rounding accumulates.
	const int64_t rate = format_.sampleRate;
	block.timestampNs =
	        startNs_ + position_ / rate * kNsPerSecond + position_ % rate * kNsPerSecond / rate;
	position_ += static_cast<int64_t>(*n);
	return true;
}

} // namespace th
