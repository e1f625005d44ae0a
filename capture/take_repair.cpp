#include "capture/take_repair.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "capture/corpus_layout.h"
#include "capture/jpeg_header.h"
#include "capture/video_packet_reader.h"
#include "platform/frames_csv.h"
#include "platform/log.h"
#include "platform/wav.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(TakeRepair)

namespace {

constexpr std::string_view kPartialSuffix = ".partial";

// frames.csv as far as its last whole line: a kill can cut the row being
// appended.
Result<std::vector<int64_t>> readJournal(const fs::path &path)
{
	std::error_code ec;
	if (!fs::exists(path, ec))
		return std::vector<int64_t>{};
	Result<std::string> text = readFile(path);
	if (!text)
		return text.error();
	const size_t end = text->rfind('\n');
	if (end == std::string::npos)
		return std::vector<int64_t>{};
	return parseFramesCsv(std::string_view(*text).substr(0, end + 1), path);
}

// Hands the whole frames of the corpus size at the start of video.avi, at
// most `limit`, to `visit` (which may fail); returns how many there were.
// Frames are streamed, not held: a take can be minutes long.
template <typename Visit>
Result<int64_t> forWholeFrames(const fs::path &path, const CorpusInfo &ci, int64_t limit,
                               Visit &&visit)
{
	std::error_code ec;
	if (!fs::exists(path, ec))
		return int64_t{ 0 };
	auto reader = VideoPacketReader::open(path);
	if (!reader) {
		TH_LOG(TakeRepair, Warning) << reader.error().message();
		return int64_t{ 0 };
	}
	std::vector<uint8_t> data;
	int64_t n = 0;
	while (n < limit) {
		Result<bool> got = (*reader)->next(data);
		if (!got) {
			TH_LOG(TakeRepair, Info) << got.error().message();
			break;
		}
		if (!*got)
			break;
		Result<JpegSize> size = jpegFrameSize(data);
		if (!size || size->width != ci.width || size->height != ci.height) {
			TH_LOG(TakeRepair, Info) << path.string() << ": frame " << n
			                         << " is not a whole JPEG of the corpus size";
			break;
		}
		if (Status s = visit(n, data); !s)
			return s.error();
		n++;
	}
	return n;
}

} // namespace

std::vector<std::string> partialTakes(const Corpus &corpus)
{
	std::vector<std::string> ids;
	std::error_code ec;
	for (const fs::directory_entry &e : fs::directory_iterator(corpus.takesDir(), ec)) {
		const std::string name = e.path().filename().string();
		if (name.size() <= 1 + kPartialSuffix.size() || name.front() != '.' ||
		    !name.ends_with(kPartialSuffix) || !e.is_directory(ec))
			continue;
		std::string id = name.substr(1, name.size() - 1 - kPartialSuffix.size());
		if (isValidTakeId(id))
			ids.push_back(std::move(id));
	}
	std::sort(ids.begin(), ids.end());
	return ids;
}

std::vector<std::string> unlistedTakes(const Corpus &corpus)
{
	const std::vector<std::string> &listed = corpus.info().takes;
	std::vector<std::string> ids;
	std::error_code ec;
	for (const fs::directory_entry &e : fs::directory_iterator(corpus.takesDir(), ec)) {
		std::string id = e.path().filename().string();
		if (!isValidTakeId(id) || !e.is_directory(ec) ||
		    std::find(listed.begin(), listed.end(), id) != listed.end())
			continue;
		Result<TakeInfo> info = readTakeJson(e.path() / corpus_file::kTakeJson);
		if (info && info->complete && info->id == id)
			ids.push_back(std::move(id));
	}
	std::sort(ids.begin(), ids.end());
	return ids;
}

Result<TakeRepair> repairPartialTake(Corpus &corpus, const std::string &id)
{
	const fs::path dir = corpus.partialTakeDir(id);
	const std::string where = dir.string() + ": ";
	TakeRepair report;
	report.id = id;
	// Cut off before its first flush: what the folder holds has no frame
	// times, so it cannot become a take, and it is less than a flush interval
	// of capture. Left, it would only block the prompt's id.
	auto remove = [&]() -> Result<TakeRepair> {
		std::error_code ec;
		fs::remove_all(dir, ec);
		if (ec)
			return Error{ ErrorCode::Io, where + "cannot remove: " + ec.message() };
		TH_LOG(TakeRepair, Info) << where << "no frame was flushed; removed";
		report.removed = true;
		return report;
	};
	std::error_code missing;
	if (!fs::exists(dir / corpus_file::kTakeJson, missing)) {
		// Killed between the folder's making and its take.json, which is
		// written before anything else: nothing was recorded into it yet.
		Result<std::vector<int64_t>> rows = readJournal(dir / corpus_file::kFrames);
		if (rows && rows->empty())
			return remove();
	}
	Result<TakeInfo> info = readTakeJson(dir / corpus_file::kTakeJson);
	if (!info)
		return info.error().withContext(where + "cannot repair (the data stays)");
	if (info->id != id)
		return Error{ ErrorCode::Corrupt,
			      where + "take.json names take \"" + info->id + "\"; the data stays" };
	const CorpusInfo &ci = corpus.info();

	Result<std::vector<int64_t>> times = readJournal(dir / corpus_file::kFrames);
	if (!times)
		return times.error().withContext(where + "cannot repair (the data stays)");
	report.framesFound = static_cast<int64_t>(times->size());
	if (report.framesFound == 0)
		return remove();
	Result<int64_t> packets =
	        forWholeFrames(dir / corpus_file::kVideo, ci, report.framesFound,
	                       [](int64_t, const std::vector<uint8_t> &) { return Status{}; });
	if (!packets)
		return packets.error();
	report.packetsFound = *packets;
	int64_t keep = std::min(report.framesFound, report.packetsFound);

	// The audio, as far as its header says (WavWriter updates it every write).
	std::unique_ptr<WavReader> wav;
	if (ci.audioRate > 0) {
		std::error_code ec;
		if (fs::exists(dir / corpus_file::kAudio, ec)) {
			auto opened = WavReader::open(dir / corpus_file::kAudio);
			if (!opened)
				return opened.error().withContext(where +
				                                  "cannot repair (the data stays)");
			if ((*opened)->info().sampleRate != ci.audioRate ||
			    (*opened)->info().channels != ci.audioChannels)
				return Error{ ErrorCode::Corrupt,
					      where + "audio.wav is not in the corpus's format; "
					              "the data stays" };
			report.audioFramesFound = (*opened)->info().frames;
			wav = std::move(*opened);
		}
		// Audio and video end within a frame of each other (take_rules.h):
		// the shorter one sets the length.
		const double rate = ci.audioRate;
		const int64_t audioForVideo = static_cast<int64_t>(
		        std::llround(static_cast<double>(keep) * rate / ci.fps));
		if (report.audioFramesFound < audioForVideo)
			keep = std::min(keep, static_cast<int64_t>(std::floor(
			                              static_cast<double>(report.audioFramesFound) *
			                              ci.fps / rate)));
		report.audioFramesKept =
		        std::min(report.audioFramesFound,
		                 static_cast<int64_t>(
		                         std::llround(static_cast<double>(keep) * rate / ci.fps)));
	}
	report.framesKept = keep;
	report.seconds = static_cast<double>(keep) / ci.fps;
	if (keep == 0)
		return Error{ ErrorCode::Corrupt,
			      where + "not one whole frame was written (" +
			              std::to_string(report.framesFound) + " rows in frames.csv, " +
			              std::to_string(report.packetsFound) +
			              " whole frames in video.avi); the data stays" };

	TakeInfo rebuilt = *info;
	auto writer = TakeWriter::beginRepair(corpus, rebuilt);
	if (!writer)
		return writer.error();
	TakeWriter &w = **writer;
	// A repair that fails leaves no repair folder behind (the partial take
	// is untouched).
	auto failed = [&w](const Error &e) {
		w.abandon();
		return e;
	};
	Result<int64_t> copied = forWholeFrames(
	        dir / corpus_file::kVideo, ci, keep,
	        [&w, &times](int64_t i, const std::vector<uint8_t> &jpeg) {
		        return w.writeEncodedFrame(jpeg, (*times)[static_cast<size_t>(i)]);
	        });
	if (!copied)
		return failed(copied.error());
	if (*copied != keep)
		return failed(
		        Error{ ErrorCode::Io, where + "video.avi changed during the repair" });
	if (wav) {
		std::vector<int16_t> buffer(4096 * static_cast<size_t>(ci.audioChannels));
		int64_t left = report.audioFramesKept;
		while (left > 0) {
			const size_t want = static_cast<size_t>(std::min<int64_t>(left, 4096));
			Result<size_t> got = wav->read(
			        std::span<int16_t>(buffer.data(), want * ci.audioChannels));
			if (!got)
				return failed(got.error());
			if (*got == 0)
				break;
			if (Status s = w.writeAudio(std::span<const int16_t>(
			            buffer.data(), *got * ci.audioChannels));
			    !s)
				return failed(s.error());
			left -= static_cast<int64_t>(*got);
		}
		report.audioFramesKept -= left;
	}
	w.setAudioStartNs(info->audioStartNs);
	if (Status s = w.commit(); !s)
		return failed(
		        s.error().withContext(where + "repair not committed (the data stays)"));
	std::error_code ec;
	fs::remove_all(dir, ec);
	if (ec)
		TH_LOG(TakeRepair, Warning)
		        << where << "repaired, but cannot remove it: " << ec.message();
	TH_LOG(TakeRepair, Info) << "take \"" << id << "\" repaired: " << keep << " of "
	                         << report.framesFound << " frames";
	return report;
}

} // namespace th
