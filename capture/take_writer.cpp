// TakeWriter (declared in corpus.h beside the Corpus it writes into).

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>

#include "capture/corpus.h"
#include "capture/corpus_layout.h"
#include "capture/jpeg_header.h"
#include "capture/mjpeg_avi_writer.h"
#include "capture/take_rules.h"
#include "platform/frames_csv.h"
#include "platform/log.h"
#include "platform/wav.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(TakeWriter)

TakeWriter::TakeWriter(Corpus &corpus, TakeInfo info, fs::path dir)
        : corpus_(corpus), width_(corpus.info().width), height_(corpus.info().height),
          fps_(corpus.info().fps), audioRate_(corpus.info().audioRate), info_(std::move(info)),
          partialDir_(std::move(dir))
{}

void TakeWriter::setJpegQuality(int quality)
{
	jpegQuality_ = std::clamp(quality, 1, 100);
}

Result<std::unique_ptr<TakeWriter>> TakeWriter::begin(Corpus &corpus, TakeInfo info)
{
	const std::string where = corpus.dir().string() + ": take \"" + info.id + "\": ";
	if (!isValidTakeId(info.id))
		return Error{
			ErrorCode::InvalidArgument,
			where + "invalid id (1-64 of A-Z a-z 0-9 _ - ., not starting with .)"
		};
	// A registered take has its folder: checking folders (not corpus.info().takes,
	// which another writer's commit may be changing) finds every existing id.
	std::error_code ec;
	if (fs::exists(corpus.takeDir(info.id), ec))
		return Error{ ErrorCode::InvalidArgument,
			      where + "folder " + corpus.takeDir(info.id).string() + " exists" };
	if (fs::exists(corpus.partialTakeDir(info.id), ec))
		return Error{
			ErrorCode::InvalidArgument,
			where + "an interrupted write left " +
			        corpus.partialTakeDir(info.id).string() +
			        " (it holds captured data): run `talkinghead corpus repair` to "
			        "finish it, or move it away"
		};

	fs::path dir = corpus.partialTakeDir(info.id);
	return beginIn(corpus, std::move(info), std::move(dir));
}

Result<std::unique_ptr<TakeWriter>> TakeWriter::beginRepair(Corpus &corpus, TakeInfo info)
{
	const std::string where = corpus.dir().string() + ": take \"" + info.id + "\": ";
	if (!isValidTakeId(info.id))
		return Error{ ErrorCode::InvalidArgument, where + "invalid id" };
	std::error_code ec;
	if (fs::exists(corpus.takeDir(info.id), ec))
		return Error{ ErrorCode::InvalidArgument,
			      where + "folder " + corpus.takeDir(info.id).string() + " exists" };
	if (!fs::is_directory(corpus.partialTakeDir(info.id), ec))
		return Error{ ErrorCode::NotFound,
			      where + "no partial folder " +
			              corpus.partialTakeDir(info.id).string() };
	// A repair folder holds only what an earlier repair derived from the
	// partial take, which is still there: it can go.
	fs::path dir = corpus.repairTakeDir(info.id);
	fs::remove_all(dir, ec);
	if (ec)
		return Error{ ErrorCode::Io, dir.string() + ": cannot remove: " + ec.message() };
	return beginIn(corpus, std::move(info), std::move(dir));
}

Result<std::unique_ptr<TakeWriter>> TakeWriter::beginIn(Corpus &corpus, TakeInfo info, fs::path dir)
{
	info.complete = false;
	info.frameCount = 0;
	info.duration = 0;
	const CorpusInfo &ci = corpus.info();
	std::unique_ptr<TakeWriter> w(new TakeWriter(corpus, std::move(info), std::move(dir)));
	if (Status s = createDirectories(w->partialDir_); !s)
		return s.error();
	// Nothing has been captured yet: a failed start leaves nothing behind.
	auto abandon = [&w](const Error &e) {
		w->finished_ = true;
		w->committed_ = true;
		w->video_.reset();
		w->audio_.reset();
		std::error_code rmEc;
		fs::remove_all(w->partialDir_, rmEc);
		return e;
	};
	auto video = MjpegAviWriter::create(w->partialDir_ / corpus_file::kVideo, ci.width,
	                                    ci.height, ci.fps);
	if (!video)
		return abandon(video.error());
	w->video_ = std::move(*video);
	if (ci.audioRate > 0) {
		auto audio = WavWriter::create(w->partialDir_ / corpus_file::kAudio, ci.audioRate,
		                               ci.audioChannels);
		if (!audio)
			return abandon(audio.error());
		w->audio_ = std::move(*audio);
	}
	// What a repair needs to finish the take if this process dies: who the
	// take is (take.json, complete = false) and the frames' times so far.
	auto journal = AppendFile::create(w->partialDir_ / corpus_file::kFrames);
	if (!journal)
		return abandon(journal.error());
	w->framesJournal_ = std::move(*journal);
	if (Status s = w->framesJournal_.append("frame,timestamp_ns\n"); !s)
		return abandon(s.error());
	if (Status s = writeTakeJson(w->partialDir_ / corpus_file::kTakeJson, w->info_); !s)
		return abandon(s.error());
	if (Status s = writeFileAtomic(w->partialDir_ / corpus_file::kTranscript,
	                               w->info_.transcript + "\n");
	    !s)
		return abandon(s.error());
	TH_LOG(TakeWriter, Debug) << "writing " << w->partialDir_.string();
	return w;
}

TakeWriter::~TakeWriter()
{
	if (committed_)
		return;
	if (!finished_) {
		if (Status s = finishFiles(false); !s)
			TH_LOG(TakeWriter, Error) << s.error().message();
	}
	TH_LOG(TakeWriter, Warning) << "take \"" << info_.id << "\" was not committed; its data "
	                            << "stays in " << partialDir_.string();
}

void TakeWriter::abandon()
{
	finished_ = true;
	committed_ = true;
	video_.reset();
	audio_.reset();
	std::error_code ec;
	fs::remove_all(partialDir_, ec);
	if (ec)
		TH_LOG(TakeWriter, Error)
		        << partialDir_.string() << ": cannot remove: " << ec.message();
}

int64_t TakeWriter::audioFrames() const
{
	return audio_ ? audio_->frames() : 0;
}

Status TakeWriter::checkTimestamp(int64_t timestampNs) const
{
	if (finished_)
		return Error{ ErrorCode::InvalidArgument,
			      partialDir_.string() + ": take is finished" };
	if (!timestamps_.empty() && timestampNs < timestamps_.back())
		return Error{ ErrorCode::InvalidArgument,
			      partialDir_.string() + ": frame " +
			              std::to_string(timestamps_.size()) + " timestamp " +
			              std::to_string(timestampNs) +
			              " is before the previous frame's" };
	return {};
}

Status TakeWriter::writeFrame(const cv::Mat &bgr, int64_t timestampNs)
{
	if (bgr.type() != CV_8UC3 || bgr.cols != width_ || bgr.rows != height_)
		return Error{ ErrorCode::InvalidArgument,
			      partialDir_.string() + ": frame must be 8-bit BGR " +
			              std::to_string(width_) + "x" + std::to_string(height_) +
			              ", got " + std::to_string(bgr.cols) + "x" +
			              std::to_string(bgr.rows) + " type " +
			              std::to_string(bgr.type()) };
	if (Status s = checkTimestamp(timestampNs); !s)
		return s;
	// Our own JPEG, stored through the same AVI writer as a camera's: one
	// container path for both, and the quality under our control.
	try {
		const std::vector<int> params = { cv::IMWRITE_JPEG_QUALITY, jpegQuality_ };
		if (!cv::imencode(".jpg", bgr, jpeg_, params))
			return Error{ ErrorCode::Internal,
				      partialDir_.string() + ": JPEG encoding failed" };
	} catch (const cv::Exception &e) {
		return Error{ ErrorCode::Internal,
			      partialDir_.string() + ": JPEG encoding failed: " + e.what() };
	}
	if (Status s = video_->write(jpeg_); !s)
		return s;
	timestamps_.push_back(timestampNs);
	return {};
}

Status TakeWriter::writeEncodedFrame(std::span<const uint8_t> mjpeg, int64_t timestampNs)
{
	Result<JpegSize> size = jpegFrameSize(mjpeg);
	if (!size)
		return size.error().withContext(partialDir_.string() + ": frame " +
		                                std::to_string(timestamps_.size()));
	if (size->width != width_ || size->height != height_)
		return Error{ ErrorCode::InvalidArgument,
			      partialDir_.string() + ": JPEG frame is " +
			              std::to_string(size->width) + "x" +
			              std::to_string(size->height) + ", the corpus is " +
			              std::to_string(width_) + "x" + std::to_string(height_) };
	if (Status s = checkTimestamp(timestampNs); !s)
		return s;
	if (Status s = video_->write(mjpeg); !s)
		return s;
	timestamps_.push_back(timestampNs);
	return {};
}

Status TakeWriter::writeAudio(std::span<const int16_t> interleaved)
{
	if (finished_)
		return Error{ ErrorCode::InvalidArgument,
			      partialDir_.string() + ": take is finished" };
	if (!audio_)
		return Error{ ErrorCode::InvalidArgument,
			      partialDir_.string() + ": the corpus has no audio (audio_rate 0)" };
	return audio_->write(interleaved);
}

Status TakeWriter::flush()
{
	if (finished_)
		return {};
	Status first;
	auto keep = [&first](Status st) {
		if (first && !st)
			first = std::move(st);
	};
	keep(video_->flush());
	// audio.wav's header is kept up to date by every write (WavWriter).
	if (journalled_ < timestamps_.size()) {
		journalRows_.clear();
		for (size_t i = journalled_; i < timestamps_.size(); i++) {
			journalRows_ += std::to_string(i);
			journalRows_ += ',';
			journalRows_ += std::to_string(timestamps_[i]);
			journalRows_ += '\n';
		}
		Status st = framesJournal_.append(journalRows_);
		if (st)
			journalled_ = timestamps_.size();
		keep(std::move(st));
	}
	if (infoDirty_) {
		Status st = writeTakeJson(partialDir_ / corpus_file::kTakeJson, info_);
		if (st)
			infoDirty_ = false;
		keep(std::move(st));
	}
	return first;
}

Status TakeWriter::validateForCommit() const
{
	const std::string where = partialDir_.string() + "/";
	const int64_t frames = frameCount();
	if (frames == 0)
		return Error{ ErrorCode::InvalidArgument,
			      partialDir_.string() + ": no frames to commit" };
	// The rules corpus check applies (take_rules.h), so that no take is
	// committed that the check would then refuse.
	auto named = [&where](const char *file, const Status &s) -> Status {
		if (s)
			return s;
		return Error{ s.error().code(), where + file + ": " + s.error().message() };
	};
	if (landmarks_.numPoints > 0)
		if (Status s =
		            named(corpus_file::kLandmarks, checkTakeLandmarks(landmarks_, frames));
		    !s)
			return s;
	if (audio_)
		if (Status s =
		            named(corpus_file::kAudio,
		                  checkTakeAudioLength(audio_->frames(), audioRate_, frames, fps_));
		    !s)
			return s;
	if (!phones_.empty()) {
		const int64_t end =
		        audio_ ? htkEndOf(audio_->frames(), audioRate_) : htkEndOf(frames, fps_);
		if (Status s = named(corpus_file::kPhones,
		                     checkTakePhones(phones_, end, audio_ ? "audio" : "video"));
		    !s)
			return s;
	}
	return {};
}

Status TakeWriter::finishFiles(bool complete)
{
	if (finished_)
		return Error{ ErrorCode::InvalidArgument,
			      partialDir_.string() + ": already finished" };
	finished_ = true;
	// Finish everything that can be finished, then report the first fault.
	Status first;
	auto keep = [&first](Status s) {
		if (first && !s)
			first = std::move(s);
	};
	if (video_)
		keep(video_->finish());
	if (audio_)
		keep(audio_->close());
	keep(framesJournal_.close());
	keep(writeFramesCsv(partialDir_ / corpus_file::kFrames, timestamps_));
	if (!phones_.empty())
		keep(writeHtkLabels(partialDir_ / corpus_file::kPhones, phones_));
	if (landmarks_.numPoints > 0)
		keep(writeLandmarksCsv(partialDir_ / corpus_file::kLandmarks, landmarks_));
	keep(writeFileAtomic(partialDir_ / corpus_file::kTranscript, info_.transcript + "\n"));
	info_.frameCount = frameCount();
	info_.duration = static_cast<double>(info_.frameCount) / fps_;
	info_.complete = complete && first.ok();
	keep(writeTakeJson(partialDir_ / corpus_file::kTakeJson, info_));
	return first;
}

Status TakeWriter::commit()
{
	if (committed_ || finished_)
		return Error{ ErrorCode::InvalidArgument,
			      partialDir_.string() + ": take already committed or finished" };
	// Validation first: a rejected commit leaves the writer open for a fix
	// (setPhones, setLandmarks) and another try.
	if (Status s = validateForCommit(); !s)
		return s;
	if (Status s = finishFiles(true); !s)
		return s;
	const fs::path target = corpus_.takeDir(info_.id);
	std::error_code ec;
	if (fs::exists(target, ec))
		return Error{ ErrorCode::InvalidArgument,
			      target.string() +
			              ": appeared while the take was written; the take "
			              "stays in " +
			              partialDir_.string() };
	if (Status s = commitRename(partialDir_, target); !s)
		return s;
	committed_ = true;
	TH_LOG(TakeWriter, Info) << "take \"" << info_.id << "\": " << info_.frameCount
	                         << " frames committed";
	return corpus_.registerTake(info_.id);
}

} // namespace th
