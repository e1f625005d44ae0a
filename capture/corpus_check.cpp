#include "capture/corpus_check.h"

#include <algorithm>
#include <cmath>

#include <opencv2/videoio.hpp>

#include "capture/corpus.h"
#include "capture/corpus_layout.h"
#include "capture/take_rules.h"
#include "platform/frames_csv.h"
#include "platform/htk_label.h"
#include "platform/landmarks_csv.h"
#include "platform/wav.h"

namespace th {

namespace {

class Checker
{
public:
	Checker(std::vector<CheckFault> &faults, const CorpusCheckOptions &options)
	        : faults_(faults), options_(options)
	{}

	void fault(const fs::path &file, std::string what)
	{
		faults_.push_back({ file, std::move(what) });
	}

	// Reader messages begin with the path; the fault already carries it.
	void fault(const fs::path &file, const Error &error)
	{
		std::string m = error.message();
		const std::string prefix = file.string();
		if (m.rfind(prefix, 0) == 0) {
			m.erase(0, prefix.size());
			if (m.rfind(": ", 0) == 0)
				m.erase(0, 2);
			else if (m.rfind(":", 0) == 0) // "file:line: ..."
				m = "line " + m.substr(1);
		}
		fault(file, m);
	}

	void checkTake(const Corpus &corpus, const std::string &id);

private:
	// Frames decoded by OpenCV's FFmpeg backend: an independent reader, and it
	// counts what actually decodes, not what the AVI header claims.
	void checkVideo(const fs::path &file, const CorpusInfo &ci, int64_t frameCount);

	std::vector<CheckFault> &faults_;
	const CorpusCheckOptions &options_;
};

void Checker::checkVideo(const fs::path &file, const CorpusInfo &ci, int64_t frameCount)
{
	int64_t decoded = 0;
	try {
		cv::VideoCapture capture;
		if (!capture.open(file.string(), cv::CAP_FFMPEG))
			return fault(file, "not a video OpenCV can decode");
		cv::Mat image;
		bool sizeReported = false;
		while (capture.read(image)) {
			if (!sizeReported && (image.cols != ci.width || image.rows != ci.height)) {
				fault(file, "frames are " + std::to_string(image.cols) + "x" +
				                    std::to_string(image.rows) +
				                    ", the corpus is " + std::to_string(ci.width) +
				                    "x" + std::to_string(ci.height));
				sizeReported = true;
			}
			decoded++;
		}
	} catch (const cv::Exception &e) {
		return fault(file, std::string("decoding failed: ") + e.what());
	}
	if (decoded != frameCount)
		fault(file, std::to_string(decoded) + " frames decode, take.json says " +
		                    std::to_string(frameCount));
}

void Checker::checkTake(const Corpus &corpus, const std::string &id)
{
	const CorpusInfo &ci = corpus.info();
	const fs::path dir = corpus.takeDir(id);
	std::error_code ec;
	if (!fs::is_directory(dir, ec))
		return fault(dir, "take listed in corpus.json has no folder");

	const fs::path takeJson = dir / corpus_file::kTakeJson;
	Result<TakeInfo> take = corpus.readTake(id);
	if (!take)
		return fault(takeJson, take.error());
	if (!take->complete)
		fault(takeJson, "\"complete\" is false");
	const int64_t frames = take->frameCount;
	const double frameSeconds = 1.0 / ci.fps;
	const double videoSeconds = static_cast<double>(frames) / ci.fps;
	if (std::abs(take->duration - videoSeconds) > frameSeconds)
		fault(takeJson, "duration " + std::to_string(take->duration) +
		                        " s does not match " + std::to_string(frames) +
		                        " frames at " + std::to_string(ci.fps) + " fps");
	if (take->videoCodec != "MJPG")
		fault(takeJson, "video_codec \"" + take->videoCodec + "\" is not MJPG");

	const fs::path video = dir / corpus_file::kVideo;
	if (!fs::exists(video, ec))
		fault(video, "missing");
	else
		checkVideo(video, ci, frames);

	const fs::path framesCsv = dir / corpus_file::kFrames;
	if (Result<std::vector<int64_t>> ts = readFramesCsv(framesCsv); !ts)
		fault(framesCsv, ts.error());
	else if (static_cast<int64_t>(ts->size()) != frames)
		fault(framesCsv, std::to_string(ts->size()) + " rows, take.json says " +
		                         std::to_string(frames) + " frames");

	const fs::path landmarks = dir / corpus_file::kLandmarks;
	if (fs::exists(landmarks, ec)) {
		if (Result<LandmarkTable> t = readLandmarksCsv(landmarks); !t)
			fault(landmarks, t.error());
		else if (Status r = checkTakeLandmarks(*t, frames); !r)
			fault(landmarks, r.error());
	}

	// The tracker's landmarks: rows of frames of this take (the tracker may
	// leave out frames it lost).
	const fs::path track = dir / corpus_file::kTrack;
	if (fs::exists(track, ec)) {
		if (Result<LandmarkTable> t = readLandmarksCsv(track); !t)
			fault(track, t.error());
		else if (!t->frame.empty() && t->frame.back() >= frames)
			fault(track, "a row for frame " + std::to_string(t->frame.back()) +
			                     ", past the take's " + std::to_string(frames) +
			                     " frames");
	}

	// The time the labels must fit into: the audio, or the video when silent.
	int64_t availableHtk = htkEndOf(frames, ci.fps);
	const fs::path audio = dir / corpus_file::kAudio;
	const bool audioPresent = fs::exists(audio, ec);
	if (ci.audioRate > 0 && !audioPresent)
		fault(audio,
		      "missing (the corpus has audio at " + std::to_string(ci.audioRate) + " Hz)");
	if (audioPresent) {
		if (Result<AudioInfo> ai = probeWav(audio); !ai) {
			fault(audio, ai.error());
		} else {
			availableHtk = htkEndOf(ai->frames, ai->sampleRate);
			if (ai->encoding != "pcm_s16")
				fault(audio, "samples are " + ai->encoding +
				                     "; a take's audio is 16-bit PCM (pcm_s16)");
			if (ai->sampleRate != ci.audioRate || ai->channels != ci.audioChannels)
				fault(audio, std::to_string(ai->sampleRate) + " Hz, " +
				                     std::to_string(ai->channels) +
				                     " channels; corpus.json says " +
				                     std::to_string(ci.audioRate) + " Hz, " +
				                     std::to_string(ci.audioChannels));
			if (Status r = checkTakeAudioLength(ai->frames, ai->sampleRate, frames,
			                                    ci.fps);
			    !r)
				fault(audio, r.error());
		}
	}

	const fs::path phones = dir / corpus_file::kPhones;
	if (fs::exists(phones, ec)) {
		if (Result<std::vector<Label>> labels = readHtkLabels(phones); !labels) {
			fault(phones, labels.error());
		} else {
			if (options_.knownPhone)
				for (size_t i = 0; i < labels->size(); i++)
					if (!options_.knownPhone((*labels)[i].name)) {
						fault(phones,
						      "label " + std::to_string(i + 1) + " is \"" +
						              (*labels)[i].name +
						              "\", not a phone of the phone set");
						break;
					}
			if (Status r = checkTakePhones(*labels, availableHtk,
			                               audioPresent ? "audio" : "video");
			    !r)
				fault(phones, r.error());
		}
	}

	const fs::path transcript = dir / corpus_file::kTranscript;
	if (Result<std::string> text = readFile(transcript, uint64_t{ 1 } << 20); !text) {
		fault(transcript, text.error());
	} else {
		std::string t = *text;
		while (!t.empty() && (t.back() == '\n' || t.back() == '\r'))
			t.pop_back();
		if (t != take->transcript)
			fault(transcript, "differs from the transcript in take.json");
	}

	for (const CorpusCheckOptions::TakeCheck &check : options_.takeChecks)
		check(dir, *take, faults_);
}

} // namespace

std::vector<CheckFault> checkCorpus(const fs::path &dir, const CorpusCheckOptions &options)
{
	std::vector<CheckFault> faults;
	Checker checker(faults, options);
	Result<Corpus> corpus = Corpus::open(dir);
	if (!corpus) {
		checker.fault(dir / corpus_file::kCorpusJson, corpus.error());
		return faults;
	}
	for (const std::string &id : corpus->info().takes)
		checker.checkTake(*corpus, id);

	// Folders under takes/ that corpus.json does not list.
	std::error_code ec;
	std::vector<fs::path> extra;
	for (fs::directory_iterator it(corpus->takesDir(), ec), end; !ec && it != end;
	     it.increment(ec)) {
		std::error_code typeEc;
		if (it->is_directory(typeEc))
			extra.push_back(it->path());
	}
	if (ec)
		checker.fault(corpus->takesDir(), "cannot list: " + ec.message());
	std::sort(extra.begin(), extra.end());
	const auto &takes = corpus->info().takes;
	for (const fs::path &p : extra) {
		const std::string name = p.filename().string();
		if (name.size() > 9 && name.front() == '.' && name.ends_with(".partial"))
			checker.fault(p, "partial take (an interrupted write; its data is kept "
			                 "here and it is not part of the corpus)");
		else if (std::find(takes.begin(), takes.end(), name) == takes.end())
			checker.fault(p, "take folder not listed in corpus.json");
	}
	return faults;
}

} // namespace th
