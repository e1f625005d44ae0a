// take_diff RECORDED_TAKE_DIR SOURCE_TAKE_DIR: whether a take recorded from a
// replayed source holds the source's own bytes. Every recorded frame must be
// the source frame of the same timestamp, byte for byte; the audio must be a
// run of the source's samples, sample for sample, placed in time within 1 ms
// of where the source has them. Prints what it compared; exits 1 on the first
// difference.
//
// take_diff --camera RECORDED_TAKE_DIR SOURCE_TAKE_DIR FPS: a take recorded
// from the fake camera serving the source's frames in a cycle. The frame
// times must be the device's (whole frame periods apart, to its microsecond
// timestamps), and each frame the source frame the device served at that
// time, byte for byte.
//
// take_diff --alsa RECORDED_TAKE_DIR RAW CARD_LOG: a take whose audio came
// from the ALSA file plugin reading RAW (S16 mono) over the test card in real
// time, which logged when it started. The recorded audio must be a run of
// RAW's samples, sample for sample, and its start time (audio_start_ns) that
// run's capture time to within 1 ms.
//
// take_diff --extract TAKE_DIR OUT_DIR: the take's MJPEG frames as
// OUT_DIR/000000.jpg, ..., for the fake camera to serve, and its audio as
// OUT_DIR/audio.raw (S16, for the ALSA file plugin).

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "capture/corpus.h"
#include "capture/corpus_layout.h"
#include "capture/video_packet_reader.h"
#include "platform/file.h"
#include "platform/frames_csv.h"
#include "platform/wav.h"

namespace {

int fail(const std::string &message)
{
	std::fprintf(stderr, "take_diff: %s\n", message.c_str());
	return 1;
}

th::Result<std::vector<std::vector<uint8_t>>> packets(const th::fs::path &avi)
{
	auto reader = th::VideoPacketReader::open(avi);
	if (!reader)
		return reader.error();
	std::vector<std::vector<uint8_t>> out;
	std::vector<uint8_t> p;
	while (true) {
		th::Result<bool> got = (*reader)->next(p);
		if (!got)
			return got.error();
		if (!*got)
			return out;
		out.push_back(p);
	}
}

} // namespace

int extract(const th::fs::path &take, const th::fs::path &out)
{
	auto frames = packets(take / th::corpus_file::kVideo);
	if (!frames)
		return fail(frames.error().message());
	std::error_code ec;
	th::fs::create_directories(out, ec);
	for (size_t i = 0; i < frames->size(); i++) {
		char name[32];
		std::snprintf(name, sizeof name, "%06zu.jpg", i);
		std::FILE *f = std::fopen((out / name).c_str(), "wb");
		if (!f || std::fwrite((*frames)[i].data(), 1, (*frames)[i].size(), f) !=
		                  (*frames)[i].size())
			return fail("cannot write " + (out / name).string());
		std::fclose(f);
	}
	auto audio = th::readWav(take / th::corpus_file::kAudio);
	if (!audio)
		return fail(audio.error().message());
	std::FILE *f = std::fopen((out / "audio.raw").c_str(), "wb");
	if (!f || std::fwrite(audio->samples.data(), sizeof(int16_t), audio->samples.size(), f) !=
	                  audio->samples.size())
		return fail("cannot write " + (out / "audio.raw").string());
	std::fclose(f);
	std::printf("%zu frames, %zu audio samples\n", frames->size(), audio->samples.size());
	return 0;
}

int compareAlsa(const th::fs::path &rec, const th::fs::path &raw, const th::fs::path &log)
{
	using namespace th;
	auto info = readTakeJson(rec / corpus_file::kTakeJson);
	auto audio = readWav(rec / corpus_file::kAudio);
	auto rawText = readFile(raw);
	auto logText = readFile(log);
	if (!info || !audio || !rawText || !logText || audio->channels != 1)
		return fail("cannot read " + rec.string() + ", " + raw.string() + " or " +
		            log.string());
	long long startNs = 0;
	if (std::sscanf(logText->c_str(), "start %lld", &startNs) != 1)
		return fail(log.string() + ": no start time");
	std::vector<int16_t> source(rawText->size() / 2);
	std::memcpy(source.data(), rawText->data(), source.size() * 2);
	const double rate = audio->sampleRate;
	const size_t n = audio->samples.size();
	const double at = static_cast<double>(info->audioStartNs - startNs) / 1e9 * rate;
	// The run of the source's samples the take holds, searched within 10 ms
	// of where its start time says.
	const long long guess = std::llround(at), window = std::llround(0.01 * rate);
	for (long long k = std::max(0LL, guess - window); k <= guess + window; k++) {
		if (static_cast<size_t>(k) + n > source.size())
			break;
		if (std::equal(audio->samples.begin(), audio->samples.end(), source.begin() + k)) {
			const double offsetMs = (at - static_cast<double>(k)) / rate * 1e3;
			std::printf(
			        "%zu audio samples identical from source sample %lld; the take's "
			        "audio start is %.3f ms from that sample's capture time\n",
			        n, k, offsetMs);
			if (std::abs(offsetMs) > 1.0)
				return fail(rec.string() + ": audio start " +
				            std::to_string(offsetMs) + " ms off its capture time");
			return 0;
		}
	}
	return fail(rec.string() + ": the audio is no run of " + raw.string() +
	            "'s samples near its start time");
}

int compareCamera(const th::fs::path &rec, const th::fs::path &src, double fps)
{
	using namespace th;
	auto times = readFramesCsv(rec / corpus_file::kFrames);
	auto got = packets(rec / corpus_file::kVideo);
	auto served = packets(src / corpus_file::kVideo);
	if (!times || !got || !served || got->empty() || served->empty() ||
	    times->size() != got->size())
		return fail("cannot read the frames of " + rec.string() + " or " + src.string());
	// A segment runs until the device was lost and reopened (a new stream,
	// on its own time grid): its first frame tells where in the cycle it is.
	const double period = 1e9 / fps;
	int64_t skipped = 0;
	int segments = 0;
	size_t start = 0, first = 0;
	for (size_t i = 0; i < got->size(); i++) {
		double periods = static_cast<double>((*times)[i] - (*times)[start]) / period;
		long long k = std::llround(periods);
		const bool reopened =
		        i > 0 &&
		        static_cast<double>((*times)[i] - (*times)[i - 1]) > 1.5 * period &&
		        std::abs(periods - static_cast<double>(k)) * period > 2000;
		if (i == 0 || reopened) {
			segments++;
			start = i;
			periods = 0;
			k = 0;
			first = served->size();
			for (size_t j = 0; j < served->size(); j++)
				if ((*served)[j] == (*got)[i]) {
					first = j;
					break;
				}
			if (first == served->size())
				return fail(rec.string() + ": frame " + std::to_string(i) +
				            " is none of the source's frames");
		}
		if (std::abs(periods - static_cast<double>(k)) * period > 2000)
			return fail(rec.string() + ": frame " + std::to_string(i) +
			            " is not a whole number of frame periods after frame " +
			            std::to_string(start));
		skipped = k - static_cast<long long>(i - start);
		const size_t j = (first + static_cast<size_t>(k)) % served->size();
		if ((*got)[i] != (*served)[j])
			return fail(rec.string() + ": frame " + std::to_string(i) +
			            " is not source frame " + std::to_string(j) +
			            ", the one served at its time");
	}
	std::printf("%zu frames identical to the source frames served at their device times; "
	            "%d stream segment(s); %lld frame periods skipped in the last\n",
	            got->size(), segments, static_cast<long long>(skipped));
	return 0;
}

int main(int argc, char **argv)
{
	using namespace th;
	if (argc == 4 && std::string(argv[1]) == "--extract")
		return extract(argv[2], argv[3]);
	if (argc == 5 && std::string(argv[1]) == "--alsa")
		return compareAlsa(argv[2], argv[3], argv[4]);
	if (argc == 5 && std::string(argv[1]) == "--camera")
		return compareCamera(argv[2], argv[3], std::atof(argv[4]));
	if (argc != 3)
		return fail("usage: take_diff RECORDED_TAKE_DIR SOURCE_TAKE_DIR | --camera "
		            "RECORDED_TAKE_DIR SOURCE_TAKE_DIR FPS | --extract TAKE_DIR OUT_DIR");
	const fs::path rec = argv[1], src = argv[2];
	auto recTimes = readFramesCsv(rec / corpus_file::kFrames);
	auto srcTimes = readFramesCsv(src / corpus_file::kFrames);
	auto recFrames = packets(rec / corpus_file::kVideo);
	auto srcFrames = packets(src / corpus_file::kVideo);
	if (!recTimes || !srcTimes || !recFrames || !srcFrames)
		return fail("cannot read the frames of " + rec.string() + " or " + src.string());
	if (recTimes->size() != recFrames->size() || recFrames->empty())
		return fail(rec.string() + ": frames.csv and video.avi disagree, or no frames");
	std::map<int64_t, size_t> byTime;
	for (size_t j = 0; j < srcTimes->size(); j++)
		byTime[(*srcTimes)[j]] = j;
	for (size_t i = 0; i < recTimes->size(); i++) {
		auto it = byTime.find((*recTimes)[i]);
		if (it == byTime.end())
			return fail(rec.string() + ": frame " + std::to_string(i) +
			            " has a time (" + std::to_string((*recTimes)[i]) +
			            ") no source frame has");
		if ((*recFrames)[i] != (*srcFrames)[it->second])
			return fail(rec.string() + ": frame " + std::to_string(i) +
			            " differs from source frame " + std::to_string(it->second));
	}

	auto recInfo = readTakeJson(rec / corpus_file::kTakeJson);
	auto srcInfo = readTakeJson(src / corpus_file::kTakeJson);
	auto recAudio = readWav(rec / corpus_file::kAudio);
	auto srcAudio = readWav(src / corpus_file::kAudio);
	if (!recInfo || !srcInfo || !recAudio || !srcAudio)
		return fail("cannot read the audio or take.json of " + rec.string() + " or " +
		            src.string());
	if (recAudio->sampleRate != srcAudio->sampleRate || recAudio->channels != 1)
		return fail("audio formats differ (or are not mono)");
	const double rate = recAudio->sampleRate;
	// Where the recorded audio starts in the source's samples.
	const double startSec =
	        static_cast<double>(recInfo->audioStartNs - srcInfo->audioStartNs) / 1e9;
	const long long k = std::llround(startSec * rate);
	const double offsetMs = (startSec - static_cast<double>(k) / rate) * 1e3;
	if (std::abs(offsetMs) > 1.0)
		return fail(rec.string() + ": audio placed " + std::to_string(offsetMs) +
		            " ms off the source's");
	const size_t n = recAudio->samples.size();
	if (k < 0 || static_cast<size_t>(k) + n > srcAudio->samples.size())
		return fail(rec.string() + ": audio runs outside the source's");
	for (size_t m = 0; m < n; m++)
		if (recAudio->samples[m] != srcAudio->samples[static_cast<size_t>(k) + m])
			return fail(rec.string() + ": audio sample " + std::to_string(m) +
			            " differs from source sample " + std::to_string(k + m));
	std::printf("%zu frames identical from source frame %zu; %zu audio samples identical "
	            "from source sample %lld, placed %.3f ms from the source's time\n",
	            recFrames->size(), byTime[(*recTimes)[0]], n, k, offsetMs);
	return 0;
}
