#include "tracking/corpus_tracking.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>

#include "capture/corpus.h"
#include "capture/corpus_layout.h"
#include "capture/source_factory.h"
#include "platform/log.h"
#include "platform/parallel.h"
#include "tracking/face_tracker.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(CorpusTracking)

void TrackStats::add(const TrackStats &o)
{
	frames += o.frames;
	reinitialised += o.reinitialised;
	detected += o.detected;
	lowConfidence += o.lowConfidence;
	iterations += o.iterations;
	seconds += o.seconds;
}

Result<TrackStats> trackSource(const FaceModel &model, const std::string &uri,
                               LandmarkTable &landmarks, FaceTrajectory *trajectory,
                               std::unique_ptr<FaceDetector> detector, int64_t lastFrame,
                               const TrackerOptions &trackerOptions)
{
	Result<std::unique_ptr<FrameSource>> src = openFrameSource(uri);
	if (!src)
		return src.error();
	if (!detector && model.boxPrior())
		detector = DlibFaceDetector::create(0);
	std::shared_ptr<const LandmarkPredictor> predictor;
	if (detector && trackerOptions.predictorRestart && model.predictorMapping()) {
		Result<std::shared_ptr<const LandmarkPredictor>> p = LandmarkPredictor::shared();
		if (p)
			predictor = std::move(*p);
		else
			TH_LOG(CorpusTracking, Warning)
			        << p.error().message()
			        << ": restarting from the face detector alone";
	}
	FaceTracker tracker(model, std::move(detector), trackerOptions, std::move(predictor));
	const int n = model.shape().numPoints();
	landmarks = {};
	landmarks.numPoints = n;
	std::vector<int64_t> frames;
	std::vector<float> conf;
	std::vector<FaceEncoding> codes;
	std::vector<float> scratch;
	TrackStats stats;
	const auto t0 = std::chrono::steady_clock::now();
	Frame buffer;
	Status read = forEachFrame(**src, buffer, [&](const Frame &frame) {
		if (lastFrame >= 0 && frame.index > lastFrame)
			return false;
		const TrackResult &r = tracker.track(frame.image);
		landmarks.frame.push_back(frame.index);
		landmarks.xy.insert(landmarks.xy.end(), r.shape.data(), r.shape.data() + 2 * n);
		landmarks.confidence.push_back(r.confidence);
		++stats.frames;
		stats.reinitialised += r.reinitialised;
		stats.detected += r.detected;
		stats.iterations += r.iterations;
		stats.lowConfidence += r.confidence < TrackerOptions{}.minConfidence;
		if (trajectory) {
			frames.push_back(frame.index);
			conf.push_back(static_cast<float>(r.confidence));
			codes.push_back(model.encode(frame.image, r.shape, scratch));
		}
		return true;
	});
	if (!read)
		return read.error();
	if (stats.frames == 0)
		return Error{ ErrorCode::InvalidArgument, uri + ": no frames" };
	if (trajectory) {
		trajectory->modelFingerprint = model.fingerprint();
		trajectory->fps = (*src)->format().fps;
		trajectory->resize(codes.size(), model.shape().numParams(),
		                   model.appearance().numParams());
		for (size_t i = 0; i < codes.size(); ++i)
			trajectory->set(i, frames[i], conf[i], codes[i]);
	}
	stats.seconds =
	        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	return stats;
}

Result<TrackStats> trackCorpus(const FaceModel &model, const fs::path &corpusDir, int threads,
                               const TakeProgress &progress)
{
	Result<Corpus> corpus = Corpus::open(corpusDir);
	if (!corpus)
		return corpus.error();
	const std::vector<std::string> &takes = corpus->info().takes;
	std::atomic<int> done{ 0 };
	std::mutex mutex;
	TrackStats total;
	std::vector<Error> errors;
	const auto t0 = std::chrono::steady_clock::now();
	const std::unique_ptr<DlibFaceDetector> detector =
	        model.boxPrior() ? DlibFaceDetector::create(0) : nullptr;
	parallelFor(takes.size(), threads, [&](size_t i) {
		const std::string &id = takes[i];
		LandmarkTable marks;
		FaceTrajectory traj;
		Result<TrackStats> s = trackSource(model, takeUri(corpusDir, id), marks, &traj,
		                                   detector ? detector->clone() : nullptr);
		Status w = s ? writeLandmarksCsv(corpus->takeDir(id) / corpus_file::kTrack, marks)
		             : Status{};
		if (s && w)
			w = writeFaceTrajectory(corpus->takeDir(id) / corpus_file::kTrackParams,
			                        traj);
		std::lock_guard lock(mutex);
		if (!s)
			errors.push_back(s.error().withContext(id));
		else if (!w)
			errors.push_back(w.error());
		else
			total.add(*s);
		if (progress)
			progress(++done, static_cast<int>(takes.size()), id);
	});
	if (!errors.empty())
		return errors.front();
	total.seconds =
	        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	return total;
}

void checkTakeTrajectory(const fs::path &takeDir, const TakeInfo &take,
                         std::vector<CheckFault> &faults)
{
	const fs::path file = takeDir / corpus_file::kTrackParams;
	std::error_code ec;
	if (!fs::exists(file, ec))
		return;
	Result<FaceTrajectory> t = readFaceTrajectory(file);
	if (!t) {
		std::string m = t.error().message();
		if (m.rfind(file.string() + ": ", 0) == 0)
			m.erase(0, file.string().size() + 2);
		faults.push_back({ file, m });
		return;
	}
	for (size_t r = 0; r < t->frames(); ++r)
		if (t->frame[r] < 0 || t->frame[r] >= take.frameCount ||
		    (r > 0 && t->frame[r] <= t->frame[r - 1])) {
			faults.push_back({ file, "row " + std::to_string(r) + " is frame " +
			                                 std::to_string(t->frame[r]) +
			                                 ": not a later frame of the take's " +
			                                 std::to_string(take.frameCount) });
			return;
		}
}

} // namespace th
