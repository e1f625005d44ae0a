#pragma once

// WAV audio through libsndfile: whole clips (readWav/writeWav) and streaming
// (WavReader/WavWriter) for takes too long to hold in memory. Samples are
// signed 16-bit, interleaved; other PCM or float encodings are converted on
// read by libsndfile.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"

struct sf_private_tag; // libsndfile's SNDFILE, kept out of this header

namespace th {

struct AudioInfo {
	int sampleRate = 0;
	int channels = 0;
	int64_t frames = 0; // sample frames (one sample per channel each)
	// How the file stores a sample: "pcm_s16" (what takes hold), "pcm_u8",
	// "pcm_s8", "pcm_s24", "pcm_s32", "float", "double" or "other". Readers
	// convert every one of them to 16-bit samples.
	std::string encoding;

	double seconds() const
	{
		return sampleRate > 0 ? static_cast<double>(frames) / sampleRate : 0.0;
	}
};

struct AudioClip {
	int sampleRate = 0;
	int channels = 0;
	std::vector<int16_t> samples; // interleaved

	size_t frames() const
	{
		return channels > 0 ? samples.size() / static_cast<size_t>(channels) : 0;
	}
	double seconds() const
	{
		return sampleRate > 0 ? static_cast<double>(frames()) / sampleRate : 0.0;
	}
};

// Rate, channels and length without reading the samples. Missing file: NotFound;
// not a WAV, or truncated (the header promises more data than the file holds):
// Corrupt, naming the file.
Result<AudioInfo> probeWav(const fs::path &path);
Result<AudioClip> readWav(const fs::path &path);

// 16-bit PCM WAV, written to a temporary file and renamed into place.
Status writeWav(const fs::path &path, const AudioClip &clip);

class WavReader
{
public:
	static Result<std::unique_ptr<WavReader>> open(const fs::path &path);
	~WavReader();
	WavReader(const WavReader &) = delete;
	WavReader &operator=(const WavReader &) = delete;

	const AudioInfo &info() const { return info_; }
	const fs::path &path() const { return path_; }

	// Reads up to out.size() / channels frames; returns the number read, 0 at the end.
	Result<size_t> read(std::span<int16_t> out);
	Status seek(int64_t frame);

private:
	WavReader(const fs::path &path, sf_private_tag *file, const AudioInfo &info,
	          bool floatData);

	fs::path path_;
	sf_private_tag *file_;
	AudioInfo info_;
	bool floatData_;
	std::vector<float> floatBuffer_;
};

// Writes 16-bit PCM WAV to `path` directly (not via a temporary file: a take's
// audio goes into a folder that is itself renamed when complete). The header is
// kept up to date after every write, so that after a crash the file still holds
// every sample written.
class WavWriter
{
public:
	static Result<std::unique_ptr<WavWriter>> create(const fs::path &path, int sampleRate,
	                                                 int channels);
	~WavWriter(); // closes; what was written stays a valid file
	WavWriter(const WavWriter &) = delete;
	WavWriter &operator=(const WavWriter &) = delete;

	Status write(std::span<const int16_t> interleaved);
	Status close();

	int64_t frames() const { return frames_; }
	int channels() const { return channels_; }
	int sampleRate() const { return sampleRate_; }
	const fs::path &path() const { return path_; }

private:
	WavWriter(const fs::path &path, sf_private_tag *file, int sampleRate, int channels);

	fs::path path_;
	sf_private_tag *file_;
	int sampleRate_;
	int channels_;
	int64_t frames_ = 0;
};

} // namespace th
