#pragma once

// The corpus format: one folder per corpus, one folder per take (one sentence).
//
//   CORPUS/corpus.json               format name and version, frame size, fps, audio
//                                    rate and channels, speaker, the list of takes
//   CORPUS/takes/<id>/take.json      transcript, frame count, duration, source, complete flag,
//                                    audio start time, video codec
//   CORPUS/takes/<id>/video.avi      MJPEG in AVI, the frames as the camera delivered them
//   CORPUS/takes/<id>/frames.csv     frame,timestamp_ns (capture clock, one row per frame)
//   CORPUS/takes/<id>/audio.wav      16-bit PCM (absent when the corpus has no audio)
//   CORPUS/takes/<id>/transcript.txt the sentence
//   CORPUS/takes/<id>/phones.lab     HTK labels (optional: written by the aligner later)
//   CORPUS/takes/<id>/landmarks.csv  frame,x0,y0,... (optional: ground truth or tracker output)
//
// A take is written into CORPUS/takes/.<id>.partial and renamed to takes/<id>
// only when complete, so an interrupted write never leaves a take that looks
// complete, and never deletes what was captured.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "capture/corpus_layout.h"
#include "platform/error.h"
#include "platform/file.h"
#include "platform/htk_label.h"
#include "platform/landmarks_csv.h"

namespace th {

inline constexpr const char *kCorpusFormatName = "talkinghead-corpus";
inline constexpr int kCorpusVersion = 1;

struct CorpusInfo {
	std::string format = kCorpusFormatName;
	int version = kCorpusVersion;
	int width = 360; // the paper's capture size (quarter DV-PAL)
	int height = 288;
	double fps = 25;
	int audioRate = 0; // Hz; 0: the corpus has no audio (e.g. a silent video imported)
	int audioChannels = 1;
	std::string speaker;
	std::vector<std::string> takes; // registered (complete) takes, in order of registration
};

struct TakeInfo {
	std::string id;
	std::string transcript;
	int64_t frameCount = 0;
	double duration = 0; // seconds: frameCount / fps
	std::string source;  // where the take came from ("fixture", "v4l2:/dev/video0", ...)
	bool complete = false;
	int64_t audioStartNs = 0; // capture-clock time of the first audio sample
	std::string videoCodec = "MJPG";
};

// Progress of a job over many takes: (takes done, all takes, the take just done).
using TakeProgress = std::function<void(int, int, const std::string &)>;

// The end of `count` samples (or frames) at `rate` per second in HTK units
// (100 ns), rounded up: a label may end up to 100 ns after the last sample,
// since HTK times cannot fall on every sample boundary (e.g. at 22050 Hz).
int64_t htkEndOf(int64_t count, double rate);

// Take ids name folders: 1-64 characters of [A-Za-z0-9_-.], not starting with '.'.
bool isValidTakeId(const std::string &id);

// Parse and validate a take.json file (used for partial takes too).
Result<TakeInfo> readTakeJson(const fs::path &file);
Status writeTakeJson(const fs::path &file, const TakeInfo &info);

class Corpus
{
public:
	// Creates a new, empty corpus in `dir` (made if missing); refuses a folder
	// that is not empty.
	static Result<Corpus> create(const fs::path &dir, const CorpusInfo &info);
	// Opens an existing corpus; validates corpus.json (format name, version, types, ranges).
	static Result<Corpus> open(const fs::path &dir);

	const CorpusInfo &info() const { return info_; }
	const fs::path &dir() const { return dir_; }
	fs::path takesDir() const { return dir_ / corpus_file::kTakesDir; }
	fs::path takeDir(const std::string &id) const { return takesDir() / id; }
	fs::path partialTakeDir(const std::string &id) const
	{
		return takesDir() / ("." + id + ".partial");
	}
	// Where a partial take is rebuilt by repairPartialTake (take_repair.h).
	fs::path repairTakeDir(const std::string &id) const
	{
		return takesDir() / ("." + id + ".repair");
	}

	// Reads takes/<id>/take.json and checks it belongs to `id`.
	Result<TakeInfo> readTake(const std::string &id) const;

	// Adds a take whose folder exists to corpus.json (atomic rewrite); registering
	// a take twice is not an error. Not safe to call from two threads at once, nor
	// from two processes on one corpus (the last rewrite wins).
	Status registerTake(const std::string &id);

private:
	Corpus(fs::path dir, CorpusInfo info) : dir_(std::move(dir)), info_(std::move(info)) {}

	fs::path dir_;
	CorpusInfo info_;
};

class MjpegAviWriter;
class WavWriter;

class TakeWriter
{
public:
	// Refuses an invalid id, or one whose folder (complete or partial) exists.
	// Writes take.json (complete = false) and the transcript at once, so that
	// an interrupted take can be told apart and repaired.
	static Result<std::unique_ptr<TakeWriter>> begin(Corpus &corpus, TakeInfo info);
	// As begin, but into the repair folder of a take whose partial folder
	// exists (replacing what an earlier, unfinished repair left there).
	static Result<std::unique_ptr<TakeWriter>> beginRepair(Corpus &corpus, TakeInfo info);
	~TakeWriter(); // without commit: finishes the files, keeps the .partial folder
	TakeWriter(const TakeWriter &) = delete;
	TakeWriter &operator=(const TakeWriter &) = delete;

	static constexpr int kDefaultJpegQuality = 90;
	// JPEG quality of writeFrame, 1-100 (values outside are clamped).
	void setJpegQuality(int quality);
	int jpegQuality() const { return jpegQuality_; }

	// A BGR (CV_8UC3) frame of the corpus size, encoded as JPEG.
	Status writeFrame(const cv::Mat &bgr, int64_t timestampNs);
	// A camera's JPEG bytes, stored as they came (their size is checked).
	Status writeEncodedFrame(std::span<const uint8_t> mjpeg, int64_t timestampNs);
	// Appended to audio.wav as it comes (the corpus's rate and channels).
	Status writeAudio(std::span<const int16_t> interleaved);

	void setAudioStartNs(int64_t ns)
	{
		info_.audioStartNs = ns;
		infoDirty_ = true;
	}

	// Makes everything written so far survive the process being killed: the
	// video and audio reach the kernel, frames.csv gains the frames' rows and
	// take.json the audio start. A recorder calls it a few times a second;
	// repairPartialTake then recovers the take up to the last flush.
	Status flush();
	void setPhones(std::vector<Label> phones) { phones_ = std::move(phones); }
	void setLandmarks(LandmarkTable table) { landmarks_ = std::move(table); }

	// Validates (landmark rows and label times against the frames and audio),
	// finishes video.avi and audio.wav, writes frames.csv, phones.lab,
	// landmarks.csv, transcript.txt and take.json (complete = true), renames the
	// folder into place and registers the take.
	Status commit();
	// Removes the partial folder and what was written into it, for a take whose
	// data is still elsewhere (an imported recording): a failure leaves nothing.
	void abandon();

	int64_t frameCount() const { return static_cast<int64_t>(timestamps_.size()); }
	int64_t audioFrames() const;
	const fs::path &partialDir() const { return partialDir_; }

private:
	TakeWriter(Corpus &corpus, TakeInfo info, fs::path dir);
	static Result<std::unique_ptr<TakeWriter>> beginIn(Corpus &corpus, TakeInfo info,
	                                                   fs::path dir);
	Status checkTimestamp(int64_t timestampNs) const;
	Status validateForCommit() const;
	Status finishFiles(bool complete);

	Corpus &corpus_;
	// The corpus's format, copied at begin: writers on other threads never read
	// the corpus while one of them commits.
	int width_;
	int height_;
	double fps_;
	int audioRate_;
	TakeInfo info_;
	int jpegQuality_ = kDefaultJpegQuality;
	fs::path partialDir_;
	std::unique_ptr<MjpegAviWriter> video_;
	std::unique_ptr<WavWriter> audio_;
	std::vector<int64_t> timestamps_;
	AppendFile framesJournal_; // frames.csv while the take is written
	size_t journalled_ = 0;    // timestamps_ already in the journal
	std::string journalRows_;  // reused row buffer
	bool infoDirty_ = false;   // take.json on disk is older than info_
	std::vector<Label> phones_;
	LandmarkTable landmarks_;
	std::vector<uint8_t> jpeg_; // reused encode buffer
	bool finished_ = false;
	bool committed_ = false;
};

} // namespace th
