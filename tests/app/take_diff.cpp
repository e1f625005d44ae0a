// take_diff RECORDED_TAKE_DIR SOURCE_TAKE_DIR: whether a take recorded from a
// replayed source holds the source's own bytes. Every recorded frame must be
// the source frame of the same timestamp, byte for byte; the audio must be a
// run of the source's samples, sample for sample, placed in time within 1 ms
// of where the source has them. Prints what it compared; exits 1 on the first
// difference.

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "capture/corpus.h"
#include "capture/corpus_layout.h"
#include "capture/video_packet_reader.h"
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

int main(int argc, char **argv)
{
	using namespace th;
	if (argc != 3)
		return fail("usage: take_diff RECORDED_TAKE_DIR SOURCE_TAKE_DIR");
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
