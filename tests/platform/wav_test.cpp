#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <sndfile.h>

#include "platform/wav.h"
#include "temp_dir.h"

namespace th {
namespace {

AudioClip sineClip(int rate, int channels, size_t frames)
{
	AudioClip c;
	c.sampleRate = rate;
	c.channels = channels;
	c.samples.resize(frames * static_cast<size_t>(channels));
	for (size_t i = 0; i < frames; i++)
		for (int ch = 0; ch < channels; ch++)
			c.samples[i * static_cast<size_t>(channels) + static_cast<size_t>(ch)] =
			        static_cast<int16_t>(std::lround(
			                12000.0 *
			                std::sin(0.01 * static_cast<double>(i) * (ch + 1))));
	return c;
}

TEST(Wav, RoundTripStereo)
{
	test::TempDir dir;
	const AudioClip clip = sineClip(11025, 2, 5000); // the paper's rate, stereo
	ASSERT_TRUE(writeWav(dir / "a.wav", clip));
	auto info = probeWav(dir / "a.wav");
	ASSERT_TRUE(info) << info.error().message();
	EXPECT_EQ(info->sampleRate, 11025);
	EXPECT_EQ(info->channels, 2);
	EXPECT_EQ(info->frames, 5000);
	EXPECT_NEAR(info->seconds(), 5000.0 / 11025, 1e-12);
	auto back = readWav(dir / "a.wav");
	ASSERT_TRUE(back) << back.error().message();
	EXPECT_EQ(back->sampleRate, 11025);
	EXPECT_EQ(back->channels, 2);
	EXPECT_EQ(back->frames(), 5000u);
	EXPECT_EQ(back->samples, clip.samples);
	// 16-bit PCM: 44-byte canonical header plus the samples.
	EXPECT_EQ(std::filesystem::file_size(dir / "a.wav"), 44u + 5000u * 4u);
	// No temporary files left beside it.
	EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
	                        std::filesystem::directory_iterator()),
	          1);
}

TEST(Wav, EmptyClip)
{
	test::TempDir dir;
	AudioClip clip;
	clip.sampleRate = 16000;
	clip.channels = 1;
	ASSERT_TRUE(writeWav(dir / "e.wav", clip));
	auto back = readWav(dir / "e.wav");
	ASSERT_TRUE(back) << back.error().message();
	EXPECT_EQ(back->frames(), 0u);
	EXPECT_EQ(back->sampleRate, 16000);
}

TEST(Wav, WriterValidates)
{
	test::TempDir dir;
	AudioClip clip = sineClip(16000, 2, 10);
	clip.samples.pop_back();
	EXPECT_FALSE(writeWav(dir / "a.wav", clip));
	clip = sineClip(0, 1, 10);
	EXPECT_FALSE(writeWav(dir / "a.wav", clip));
	EXPECT_FALSE(std::filesystem::exists(dir / "a.wav"));
}

void expectCorrupt(const fs::path &file, const std::string &needle)
{
	for (int probe = 0; probe < 2; probe++) {
		std::string message;
		ErrorCode code{};
		if (probe) {
			auto r = probeWav(file);
			ASSERT_FALSE(r) << file;
			message = r.error().message();
			code = r.error().code();
		} else {
			auto r = readWav(file);
			ASSERT_FALSE(r) << file;
			message = r.error().message();
			code = r.error().code();
		}
		EXPECT_EQ(code, ErrorCode::Corrupt) << message;
		EXPECT_NE(message.find(file.string()), std::string::npos) << message;
		EXPECT_NE(message.find(needle), std::string::npos) << message;
	}
}

TEST(Wav, TruncatedFileIsCorrupt)
{
	test::TempDir dir;
	ASSERT_TRUE(writeWav(dir / "t.wav", sineClip(16000, 1, 4000)));
	const auto size = std::filesystem::file_size(dir / "t.wav");
	std::filesystem::resize_file(dir / "t.wav", size / 2);
	expectCorrupt(dir / "t.wav", "truncated");
	// Cut inside the header.
	std::filesystem::resize_file(dir / "t.wav", 30);
	expectCorrupt(dir / "t.wav", "truncated");
	std::filesystem::resize_file(dir / "t.wav", 6);
	expectCorrupt(dir / "t.wav", "too short");
}

TEST(Wav, NonWavIsCorrupt)
{
	test::TempDir dir;
	test::writeText(dir / "text.wav", "this is not audio at all, just some words in a file\n");
	expectCorrupt(dir / "text.wav", "not a readable WAV");

	// A real audio file of another format (AIFF) is not taken for a WAV.
	SF_INFO info{};
	info.samplerate = 8000;
	info.channels = 1;
	info.format = SF_FORMAT_AIFF | SF_FORMAT_PCM_16;
	SNDFILE *f = sf_open((dir / "aiff.wav").c_str(), SFM_WRITE, &info);
	ASSERT_NE(f, nullptr);
	const short samples[4] = { 1, 2, 3, 4 };
	sf_writef_short(f, samples, 4);
	sf_close(f);
	expectCorrupt(dir / "aiff.wav", "not a WAV");
}

TEST(Wav, MissingFileIsNotFound)
{
	test::TempDir dir;
	auto r = readWav(dir / "none.wav");
	ASSERT_FALSE(r);
	EXPECT_EQ(r.error().code(), ErrorCode::NotFound);
	EXPECT_NE(r.error().message().find("none.wav"), std::string::npos);
}

TEST(Wav, FloatWavIsScaledToInt16)
{
	test::TempDir dir;
	SF_INFO info{};
	info.samplerate = 8000;
	info.channels = 1;
	info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
	SNDFILE *f = sf_open((dir / "f.wav").c_str(), SFM_WRITE, &info);
	ASSERT_NE(f, nullptr);
	const float samples[3] = { 0.5f, -0.25f, 0.0f };
	sf_writef_float(f, samples, 3);
	sf_close(f);
	auto clip = readWav(dir / "f.wav");
	ASSERT_TRUE(clip) << clip.error().message();
	ASSERT_EQ(clip->samples.size(), 3u);
	EXPECT_NEAR(clip->samples[0], 16384, 1);
	EXPECT_NEAR(clip->samples[1], -8192, 1);
	EXPECT_EQ(clip->samples[2], 0);
}

TEST(Wav, StreamingReaderAndWriter)
{
	test::TempDir dir;
	const AudioClip clip = sineClip(8000, 2, 1234);
	{
		auto w = WavWriter::create(dir / "s.wav", 8000, 2);
		ASSERT_TRUE(w) << w.error().message();
		// Chunks of uneven sizes.
		size_t done = 0;
		for (size_t chunk : { 2u, 200u, 1000u, 32u }) {
			const size_t n = chunk * 2;
			ASSERT_TRUE((*w)->write(std::span(clip.samples).subspan(done, n)));
			done += n;
			// The header is kept current: the file is complete after every write,
			// as it would be after a crash.
			auto probe = probeWav(dir / "s.wav");
			ASSERT_TRUE(probe) << probe.error().message();
			EXPECT_EQ(probe->frames, static_cast<int64_t>(done / 2));
		}
		EXPECT_EQ((*w)->frames(), 1234);
		const int16_t half[1] = { 7 };
		EXPECT_FALSE((*w)->write(half)); // not a whole stereo frame
		ASSERT_TRUE((*w)->close());
		EXPECT_FALSE((*w)->write(clip.samples));
	}
	auto r = WavReader::open(dir / "s.wav");
	ASSERT_TRUE(r) << r.error().message();
	std::vector<int16_t> all;
	std::vector<int16_t> buf(100 * 2);
	while (true) {
		auto n = (*r)->read(buf);
		ASSERT_TRUE(n);
		if (*n == 0)
			break;
		all.insert(all.end(), buf.begin(), buf.begin() + static_cast<long>(*n * 2));
	}
	EXPECT_EQ(all, clip.samples);
	ASSERT_TRUE((*r)->seek(1000));
	auto n = (*r)->read(buf);
	ASSERT_TRUE(n);
	EXPECT_EQ(*n, 100u);
	EXPECT_EQ(buf[0], clip.samples[2000]);
	EXPECT_FALSE((*r)->seek(5000));
}

// A 16-bit mono PCM header with the given fmt fields and 100 samples.
std::string wavWithFormat(uint16_t tag, uint16_t channels, uint32_t rate, uint16_t bits)
{
	std::string w = "RIFF";
	auto u32 = [&](uint32_t v) { w.append(reinterpret_cast<const char *>(&v), 4); };
	auto u16 = [&](uint16_t v) { w.append(reinterpret_cast<const char *>(&v), 2); };
	u32(36 + 200);
	w += "WAVEfmt ";
	u32(16);
	u16(tag);
	u16(channels);
	u32(rate);
	u32(rate * 2);
	u16(2);
	u16(bits);
	w += "data";
	u32(200);
	w.append(200, '\0');
	return w;
}

TEST(Wav, FormatFaultsAreNamedInPlainWords)
{
	test::TempDir dir;
	const fs::path path = dir / "f.wav";
	const std::vector<std::pair<std::string, std::string>> cases = {
		{ wavWithFormat(1, 0, 16000, 16), "0 channels" },
		{ wavWithFormat(1, 65, 16000, 16), "65 channels" },
		{ wavWithFormat(1, 1, 0, 16), "a sample rate of 0 Hz" },
		{ wavWithFormat(1, 1, 5000000, 16), "a sample rate of 5000000 Hz" },
		{ wavWithFormat(1, 1, 16000, 0), "0 bits a sample" },
		{ wavWithFormat(1, 1, 16000, 12), "12 bits a sample" },
		{ wavWithFormat(9, 1, 16000, 16), "format tag 9" },
	};
	for (const auto &[bytes, needle] : cases) {
		test::writeText(path, bytes);
		Result<AudioInfo> probed = probeWav(path);
		Result<AudioClip> read = readWav(path);
		ASSERT_FALSE(probed) << needle;
		ASSERT_FALSE(read) << needle;
		EXPECT_EQ(probed.error().message().rfind(path.string() + ": " + needle, 0), 0u)
		        << probed.error().message();
		EXPECT_EQ(read.error().message().rfind(path.string() + ": " + needle, 0), 0u)
		        << read.error().message();
	}
	test::writeText(path, wavWithFormat(1, 1, 16000, 16));
	Result<AudioInfo> ok = probeWav(path);
	ASSERT_TRUE(ok) << ok.error().message();
	EXPECT_EQ(ok->encoding, "pcm_s16");
}

TEST(Wav, ProbeTellsHowSamplesAreStored)
{
	test::TempDir dir;
	const AudioClip clip = sineClip(8000, 1, 800);
	for (const auto &[format, name] :
	     { std::pair{ SF_FORMAT_PCM_U8, "pcm_u8" }, std::pair{ SF_FORMAT_PCM_16, "pcm_s16" },
	       std::pair{ SF_FORMAT_PCM_24, "pcm_s24" }, std::pair{ SF_FORMAT_PCM_32, "pcm_s32" },
	       std::pair{ SF_FORMAT_FLOAT, "float" }, std::pair{ SF_FORMAT_DOUBLE, "double" } }) {
		const fs::path path = dir / (std::string(name) + ".wav");
		SF_INFO info{};
		info.samplerate = clip.sampleRate;
		info.channels = 1;
		info.format = SF_FORMAT_WAV | format;
		SNDFILE *f = sf_open(path.c_str(), SFM_WRITE, &info);
		ASSERT_NE(f, nullptr);
		sf_write_short(f, clip.samples.data(),
		               static_cast<sf_count_t>(clip.samples.size()));
		sf_close(f);
		Result<AudioInfo> probed = probeWav(path);
		ASSERT_TRUE(probed) << probed.error().message();
		EXPECT_EQ(probed->encoding, name);
		Result<AudioClip> back = readWav(path);
		ASSERT_TRUE(back) << back.error().message();
		EXPECT_EQ(back->samples.size(), clip.samples.size()) << name;
	}
}

} // namespace
} // namespace th
