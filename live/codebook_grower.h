#pragma once

// Growing the codebook while the speaker talks (`live --record`). The live
// tracker's fit of every frame is kept for a while (TrackLog); when a take is
// committed, the fits of its frames become its track.params and track.csv (the
// live tracking, no second pass), its audio is force-aligned to its transcript
// (phones.lab), and the take is appended to the codebook (Section 4), which is
// then saved atomically. A CodebookGrower does this on a thread of its own, so a
// take's end never holds up the frame loop, and a speaker can start from an
// empty or small codebook and watch it grow.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "capture/corpus_layout.h"
#include "live/live_pipeline.h"
#include "platform/error.h"
#include "platform/file.h"
#include "platform/landmarks_csv.h"
#include "synth/codebook.h"
#include "synth/speech/forced_aligner.h"
#include "tracking/face_model.h"
#include "tracking/face_trajectory.h"

namespace th {

// The last `capacity` tracked frames, in a ring allocated at construction:
// tracked() copies into it and allocates nothing.
class TrackLog : public TrackListener
{
public:
	TrackLog(const FaceModel &model, size_t capacity);

	void tracked(const TrackedSample &sample) override;

	// The fits of the frames stamped `frameTimes` (a take's frames.csv) as
	// rows of `trajectory` and `landmarks`, numbered by their position in
	// `frameTimes`. Frames the tracker never saw (dropped before it, or older
	// than the log) are missing from both; their number is returned.
	int64_t collect(std::span<const int64_t> frameTimes, FaceTrajectory &trajectory,
	                LandmarkTable &landmarks) const;

	size_t capacity() const { return entries_.size(); }

	// Waits until the log holds the fit of a frame stamped at or after
	// `timestampNs` (the tracker may be behind the recorder), the log is
	// closed, or `timeoutMs` passes. False on the timeout.
	bool waitFor(int64_t timestampNs, int timeoutMs) const;
	// No more fits come (the pipeline ended): waits end.
	void close();

private:
	struct Entry {
		int64_t timestampNs = 0;
		float confidence = 0;
		ShapeVector landmarks;
		FaceEncoding encoding;
	};

	uint32_t fingerprint_;
	int points_;
	mutable std::mutex mutex_;
	mutable std::condition_variable logged_;
	std::vector<Entry> entries_;
	size_t next_ = 0;  // where the next sample goes
	size_t count_ = 0; // samples held
	int64_t newestNs_ = std::numeric_limits<int64_t>::min();
	bool closed_ = false;
};

struct GrowerOptions {
	// The codebook to extend (made when missing). Empty: the takes are
	// aligned and their live tracking stored, and no codebook is kept.
	fs::path codebook;
	ForcedAlignerOptions aligner;
	CodebookOptions codebookOptions;
};

// What became of one take.
struct GrownTake {
	std::string id;
	bool ok = false;
	std::string error;   // when not ok
	int64_t frames = 0;  // frames of the take
	int64_t missing = 0; // of those, frames the live tracker did not fit
	size_t labels = 0;   // phone labels aligned
	bool inCodebook = false;
	size_t codebookTakes = 0; // the codebook's, after this take
	size_t codebookSegments = 0;
	int observedPhones = 0;
	double seconds = 0; // the work for this take
};

class CodebookGrower
{
public:
	// Borrows `model` and `log`. Loads the codebook when it exists (it must be
	// the model's) and makes the aligner now, so that a bad codebook or a
	// missing acoustic model is refused before anything is recorded.
	static Result<std::unique_ptr<CodebookGrower>> create(const fs::path &corpusDir,
	                                                      const FaceModel &model,
	                                                      const TrackLog &log,
	                                                      const GrowerOptions &options);
	// Finishes the takes queued (finish()).
	~CodebookGrower();
	CodebookGrower(const CodebookGrower &) = delete;
	CodebookGrower &operator=(const CodebookGrower &) = delete;

	// A committed take of the corpus, to align, encode and append.
	void add(const std::string &takeId);
	// The next take done since the last call.
	std::optional<GrownTake> result();
	// Waits until every take added is done.
	void finish();
	// Takes added and not yet done.
	size_t pending() const;

private:
	CodebookGrower(const fs::path &corpusDir, const FaceModel &model, const TrackLog &log,
	               const GrowerOptions &options);
	void loop();
	GrownTake grow(const std::string &id);

	fs::path corpusDir_;
	const FaceModel &model_;
	const TrackLog &log_;
	GrowerOptions options_;
	std::unique_ptr<ForcedAligner> aligner_;
	std::unique_ptr<Codebook> codebook_; // the worker's; null while empty

	mutable std::mutex mutex_;
	std::condition_variable wake_, idle_;
	std::deque<std::string> queue_;
	std::deque<GrownTake> done_;
	bool busy_ = false;
	bool exit_ = false;
	std::thread thread_;
};

} // namespace th
