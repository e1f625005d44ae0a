#include "platform/wav.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>

#include <fcntl.h>
#include <sndfile.h>
#include <sys/stat.h>
#include <unistd.h>

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(Wav)

namespace {

constexpr int kMaxChannels = 64;
constexpr int kMaxSampleRate = 1'000'000;
// readWav holds the whole clip: refuse more than this many samples (1 GiB of
// int16) rather than trying; WavReader streams longer files.
constexpr int64_t kMaxClipSamples = int64_t{ 1 } << 29;

uint32_t le32(const uint8_t *p, bool bigEndian)
{
	if (bigEndian)
		return uint32_t{ p[0] } << 24 | uint32_t{ p[1] } << 16 | uint32_t{ p[2] } << 8 |
		       p[3];
	return uint32_t{ p[3] } << 24 | uint32_t{ p[2] } << 16 | uint32_t{ p[1] } << 8 | p[0];
}

// libsndfile opens a truncated WAV without complaint and reports however many
// frames the file still holds, so a cut-off take would look merely short. We
// walk the RIFF chunks ourselves (a few preads) and compare the sizes the header
// promises with the file's size. RF64 keeps its sizes elsewhere; it is left to
// libsndfile.
Status checkRiffSizes(const fs::path &path)
{
	int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
	if (fd < 0)
		return Error{ ErrorCode::Io,
			      path.string() + ": cannot open: " + std::strerror(errno) };
	struct stat st {
	};
	if (::fstat(fd, &st) != 0) {
		::close(fd);
		return Error{ ErrorCode::Io, path.string() + ": cannot stat" };
	}
	const uint64_t fileSize = static_cast<uint64_t>(st.st_size);
	auto readAt = [&](uint64_t offset, uint8_t *buf, size_t n) {
		return ::pread(fd, buf, n, static_cast<off_t>(offset)) == static_cast<ssize_t>(n);
	};
	auto corrupt = [&](const std::string &what) {
		::close(fd);
		return Status(Error{ ErrorCode::Corrupt, path.string() + ": " + what });
	};

	std::array<uint8_t, 12> riff{};
	if (!readAt(0, riff.data(), riff.size()))
		return corrupt("too short to be a WAV file (" + std::to_string(fileSize) +
		               " bytes)");
	const bool little = std::memcmp(riff.data(), "RIFF", 4) == 0;
	const bool big = std::memcmp(riff.data(), "RIFX", 4) == 0;
	if (!little && !big) {
		::close(fd);
		return {}; // RF64 or not a WAV at all: libsndfile decides
	}
	if (std::memcmp(riff.data() + 8, "WAVE", 4) != 0)
		return corrupt("a RIFF file but not WAVE");
	const uint64_t riffEnd = uint64_t{ le32(riff.data() + 4, big) } + 8;
	// One byte of slack: some writers leave out the pad byte after an odd-sized
	// last chunk; no sample is missing then.
	if (riffEnd > fileSize + 1)
		return corrupt("truncated: the RIFF header declares " + std::to_string(riffEnd) +
		               " bytes, the file has " + std::to_string(fileSize));

	uint64_t offset = 12;
	while (offset + 8 <= fileSize) {
		std::array<uint8_t, 8> chunk{};
		if (!readAt(offset, chunk.data(), chunk.size()))
			return corrupt("truncated inside a chunk header");
		const uint64_t size = le32(chunk.data() + 4, big);
		const uint64_t end = offset + 8 + size;
		if (end > fileSize)
			return corrupt(
			        "truncated: chunk \"" +
			        std::string(reinterpret_cast<const char *>(chunk.data()), 4) +
			        "\" declares " + std::to_string(size) + " bytes at offset " +
			        std::to_string(offset) + ", the file has " +
			        std::to_string(fileSize));
		if (std::memcmp(chunk.data(), "fmt ", 4) == 0) {
			// The format's numbers, in our words: libsndfile's own messages
			// for these ("SF_INFO struct incomplete") name no fault a user knows.
			std::array<uint8_t, 16> fmt{};
			if (size < fmt.size() || !readAt(offset + 8, fmt.data(), fmt.size()))
				return corrupt("the fmt chunk is too short");
			auto u16 = [&](size_t at) {
				return big ? uint32_t{ fmt[at] } << 8 | fmt[at + 1]
				           : uint32_t{ fmt[at + 1] } << 8 | fmt[at];
			};
			const uint32_t tag = u16(0), channels = u16(2), bits = u16(14);
			const uint32_t rate = le32(fmt.data() + 4, big);
			if (tag != 1 && tag != 3 && tag != 0xFFFE)
				return corrupt("format tag " + std::to_string(tag) +
				               " is neither PCM nor floating point");
			if (channels < 1 || channels > kMaxChannels)
				return corrupt(std::to_string(channels) + " channels");
			if (rate < 1 || rate > kMaxSampleRate)
				return corrupt("a sample rate of " + std::to_string(rate) + " Hz");
			if (bits != 8 && bits != 16 && bits != 24 && bits != 32 && bits != 64)
				return corrupt(std::to_string(bits) + " bits a sample");
		}
		if (std::memcmp(chunk.data(), "data", 4) == 0) {
			::close(fd);
			return {};
		}
		offset = end + (size & 1);
	}
	return corrupt("no data chunk");
}

struct OpenedWav {
	SNDFILE *file;
	AudioInfo info;
	bool floatData;
};

Result<OpenedWav> openForRead(const fs::path &path)
{
	if (Status s = checkInputFile(path); !s)
		return s.error();
	if (Status s = checkRiffSizes(path); !s)
		return s.error();

	SF_INFO sfinfo{};
	SNDFILE *file = sf_open(path.c_str(), SFM_READ, &sfinfo);
	if (!file)
		return Error{ ErrorCode::Corrupt, path.string() + ": not a readable WAV file: " +
			                                  sf_strerror(nullptr) };
	const int major = sfinfo.format & SF_FORMAT_TYPEMASK;
	std::string fault;
	if (major != SF_FORMAT_WAV && major != SF_FORMAT_WAVEX && major != SF_FORMAT_RF64)
		fault = "not a WAV file (another audio format)";
	else if (sfinfo.channels < 1 || sfinfo.channels > kMaxChannels)
		fault = "unsupported channel count " + std::to_string(sfinfo.channels);
	else if (sfinfo.samplerate < 1 || sfinfo.samplerate > kMaxSampleRate)
		fault = "implausible sample rate " + std::to_string(sfinfo.samplerate);
	else if (sfinfo.frames < 0)
		fault = "unknown length";
	if (!fault.empty()) {
		sf_close(file);
		return Error{ ErrorCode::Corrupt, path.string() + ": " + fault };
	}
	AudioInfo info;
	info.sampleRate = sfinfo.samplerate;
	info.channels = sfinfo.channels;
	info.frames = sfinfo.frames;
	const int sub = sfinfo.format & SF_FORMAT_SUBMASK;
	switch (sub) {
	case SF_FORMAT_PCM_16:
		info.encoding = "pcm_s16";
		break;
	case SF_FORMAT_PCM_U8:
		info.encoding = "pcm_u8";
		break;
	case SF_FORMAT_PCM_S8:
		info.encoding = "pcm_s8";
		break;
	case SF_FORMAT_PCM_24:
		info.encoding = "pcm_s24";
		break;
	case SF_FORMAT_PCM_32:
		info.encoding = "pcm_s32";
		break;
	case SF_FORMAT_FLOAT:
		info.encoding = "float";
		break;
	case SF_FORMAT_DOUBLE:
		info.encoding = "double";
		break;
	default:
		info.encoding = "other";
	}
	return OpenedWav{ file, info, sub == SF_FORMAT_FLOAT || sub == SF_FORMAT_DOUBLE };
}

} // namespace

Result<AudioInfo> probeWav(const fs::path &path)
{
	auto opened = openForRead(path);
	if (!opened)
		return opened.error();
	sf_close(opened->file);
	return opened->info;
}

Result<AudioClip> readWav(const fs::path &path)
{
	auto reader = WavReader::open(path);
	if (!reader)
		return reader.error();
	const AudioInfo &info = (*reader)->info();
	const int64_t samples = info.frames * info.channels;
	if (samples > kMaxClipSamples)
		return Error{ ErrorCode::Unsupported,
			      path.string() + ": " + std::to_string(info.frames) +
			              " frames are too many to read at once (stream it)" };
	AudioClip clip;
	clip.sampleRate = info.sampleRate;
	clip.channels = info.channels;
	clip.samples.resize(static_cast<size_t>(samples));
	auto n = (*reader)->read(clip.samples);
	if (!n)
		return n.error();
	if (static_cast<int64_t>(*n) != info.frames)
		return Error{ ErrorCode::Corrupt, path.string() + ": read " + std::to_string(*n) +
			                                  " of " + std::to_string(info.frames) +
			                                  " frames" };
	return clip;
}

namespace {

// The writer names the temporary file it writes; the user knows only `path`.
Error namingTarget(const Error &e, const fs::path &tmp, const fs::path &path)
{
	const std::string &m = e.message();
	if (m.compare(0, tmp.string().size(), tmp.string()) == 0)
		return { e.code(), path.string() + m.substr(tmp.string().size()) };
	return e.withContext(path.string());
}

} // namespace

Status writeWav(const fs::path &path, const AudioClip &clip)
{
	if (clip.channels > 0 && clip.samples.size() % static_cast<size_t>(clip.channels) != 0)
		return Error{ ErrorCode::InvalidArgument,
			      path.string() + ": sample count is not a multiple of the channels" };
	fs::path tmp = temporarySibling(path);
	std::error_code ec;
	auto writer = WavWriter::create(tmp, clip.sampleRate, clip.channels);
	if (!writer) {
		// libsndfile may have created the file before its header write failed.
		fs::remove(tmp, ec);
		return namingTarget(writer.error(), tmp, path);
	}
	Status s = (*writer)->write(clip.samples);
	if (s)
		s = (*writer)->close();
	if (!s) {
		fs::remove(tmp, ec);
		return namingTarget(s.error(), tmp, path);
	}
	s = commitRename(tmp, path);
	if (!s)
		fs::remove(tmp, ec);
	return s;
}

WavReader::WavReader(const fs::path &path, sf_private_tag *file, const AudioInfo &info,
                     bool floatData)
        : path_(path), file_(file), info_(info), floatData_(floatData)
{}

WavReader::~WavReader()
{
	sf_close(file_);
}

Result<std::unique_ptr<WavReader>> WavReader::open(const fs::path &path)
{
	auto opened = openForRead(path);
	if (!opened)
		return opened.error();
	return std::unique_ptr<WavReader>(
	        new WavReader(path, opened->file, opened->info, opened->floatData));
}

Result<size_t> WavReader::read(std::span<int16_t> out)
{
	const sf_count_t want = static_cast<sf_count_t>(out.size()) / info_.channels;
	if (want == 0)
		return size_t{ 0 };
	sf_count_t got = 0;
	if (floatData_) {
		// libsndfile reads float samples into shorts unscaled (mostly zeros) or
		// scaled by the file's peak; we want the fixed mapping 1.0 -> 32768
		// (the inverse of its own int16 -> float conversion), clipped.
		floatBuffer_.resize(static_cast<size_t>(want) *
		                    static_cast<size_t>(info_.channels));
		got = sf_readf_float(file_, floatBuffer_.data(), want);
		const size_t n = static_cast<size_t>(std::max<sf_count_t>(got, 0)) *
		                 static_cast<size_t>(info_.channels);
		for (size_t i = 0; i < n; i++) {
			const float v = std::nearbyint(floatBuffer_[i] * 32768.0f);
			out[i] = static_cast<int16_t>(std::clamp(v, -32768.0f, 32767.0f));
		}
	} else {
		got = sf_readf_short(file_, out.data(), want);
	}
	if (got < 0 || (got < want && sf_error(file_) != SF_ERR_NO_ERROR))
		return Error{ ErrorCode::Io,
			      path_.string() + ": read failed: " + sf_strerror(file_) };
	return static_cast<size_t>(got);
}

Status WavReader::seek(int64_t frame)
{
	if (frame < 0 || frame > info_.frames)
		return Error{ ErrorCode::InvalidArgument,
			      path_.string() + ": seek to frame " + std::to_string(frame) +
			              " outside 0.." + std::to_string(info_.frames) };
	if (sf_seek(file_, frame, SEEK_SET) != frame)
		return Error{ ErrorCode::Io,
			      path_.string() + ": seek failed: " + sf_strerror(file_) };
	return {};
}

WavWriter::WavWriter(const fs::path &path, sf_private_tag *file, int sampleRate, int channels)
        : path_(path), file_(file), sampleRate_(sampleRate), channels_(channels)
{}

WavWriter::~WavWriter()
{
	if (Status s = close(); !s)
		TH_LOG(Wav, Error) << s.error().message();
}

Result<std::unique_ptr<WavWriter>> WavWriter::create(const fs::path &path, int sampleRate,
                                                     int channels)
{
	if (sampleRate < 1 || sampleRate > kMaxSampleRate || channels < 1 ||
	    channels > kMaxChannels)
		return Error{ ErrorCode::InvalidArgument,
			      path.string() + ": unsupported format " + std::to_string(sampleRate) +
			              " Hz, " + std::to_string(channels) + " channels" };
	SF_INFO sfinfo{};
	sfinfo.samplerate = sampleRate;
	sfinfo.channels = channels;
	sfinfo.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
	SNDFILE *file = sf_open(path.c_str(), SFM_WRITE, &sfinfo);
	if (!file)
		return Error{ ErrorCode::Io,
			      path.string() + ": cannot create WAV file: " + sf_strerror(nullptr) };
	sf_command(file, SFC_SET_UPDATE_HEADER_AUTO, nullptr, SF_TRUE);
	return std::unique_ptr<WavWriter>(new WavWriter(path, file, sampleRate, channels));
}

Status WavWriter::write(std::span<const int16_t> interleaved)
{
	if (!file_)
		return Error{ ErrorCode::InvalidArgument, path_.string() + ": write after close" };
	if (interleaved.size() % static_cast<size_t>(channels_) != 0)
		return Error{ ErrorCode::InvalidArgument,
			      path_.string() + ": " + std::to_string(interleaved.size()) +
			              " samples do not fill whole frames of " +
			              std::to_string(channels_) + " channels" };
	const sf_count_t n = static_cast<sf_count_t>(interleaved.size()) / channels_;
	if (n == 0)
		return {};
	if (sf_writef_short(file_, interleaved.data(), n) != n)
		return Error{ ErrorCode::Io,
			      path_.string() + ": write failed: " + sf_strerror(file_) };
	frames_ += n;
	return {};
}

Status WavWriter::close()
{
	if (!file_)
		return {};
	sf_write_sync(file_);
	int rc = sf_close(file_);
	file_ = nullptr;
	if (rc != 0)
		return Error{ ErrorCode::Io,
			      path_.string() + ": closing failed: " + sf_error_number(rc) };
	return {};
}

} // namespace th
