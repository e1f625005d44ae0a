#pragma once

// Tracking a whole source, or every take of a corpus (one take per worker), and
// encoding each frame in face space (Section 4).

#include <functional>
#include <memory>
#include <string>

#include "capture/corpus.h"
#include "capture/corpus_check.h"
#include "platform/error.h"
#include "platform/file.h"
#include "platform/landmarks_csv.h"
#include "tracking/face_detector.h"
#include "tracking/face_model.h"
#include "tracking/face_tracker.h"
#include "tracking/face_trajectory.h"

namespace th {

struct TrackStats {
	int64_t frames = 0;
	int64_t reinitialised = 0; // frames that started again from the detector or the prior
	int64_t detected = 0;      // of those, frames where the detector found a face
	int64_t lowConfidence = 0; // frames left below the tracker's confidence threshold
	int64_t iterations = 0;    // fitting iterations, all levels, of the fits kept
	double seconds = 0;        // wall time of tracking and encoding

	void add(const TrackStats &o);
};

// Track every frame of `uri` (up to frame `lastFrame` when it is not negative);
// fills `landmarks` (with confidence) and, when not null, the face-space
// trajectory. Without a detector, one is made when the model has a box prior.
Result<TrackStats> trackSource(const FaceModel &model, const std::string &uri,
                               LandmarkTable &landmarks, FaceTrajectory *trajectory,
                               std::unique_ptr<FaceDetector> detector = nullptr,
                               int64_t lastFrame = -1, const TrackerOptions &tracker = {});

// Track every take of a corpus, `threads` at a time (0: every core), writing
// track.csv and track.params into each take. Progress: (done, all, take id).
Result<TrackStats> trackCorpus(const FaceModel &model, const fs::path &corpus, int threads,
                               const TakeProgress &progress);

// `corpus check`'s look at a take's track.params, the file trackCorpus
// writes (CorpusCheckOptions::takeChecks): when present it must read (magic,
// version, checksum, sizes) and hold rows of frames of the take, in order.
// Which model it was made with is not checked: the corpus does not name one.
void checkTakeTrajectory(const fs::path &takeDir, const TakeInfo &take,
                         std::vector<CheckFault> &faults);

} // namespace th
