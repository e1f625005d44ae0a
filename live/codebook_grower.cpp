#include "live/codebook_grower.h"

#include <algorithm>
#include <chrono>

#include "capture/corpus.h"
#include "platform/frames_csv.h"
#include "platform/htk_label.h"
#include "platform/log.h"
#include "synth/speech/corpus_alignment.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(CodebookGrower)

TrackLog::TrackLog(const FaceModel &model, size_t capacity)
        : fingerprint_(model.fingerprint()), points_(model.shape().numPoints()),
          entries_(std::max<size_t>(1, capacity))
{
	for (Entry &e : entries_) {
		e.landmarks = ShapeVector::Zero(2 * points_);
		e.encoding.bs = Eigen::VectorXd::Zero(model.shape().numParams());
		e.encoding.ba = Eigen::VectorXd::Zero(model.appearance().numParams());
	}
}

void TrackLog::tracked(const TrackedSample &sample)
{
	std::lock_guard lock(mutex_);
	Entry &e = entries_[next_];
	e.timestampNs = sample.timestampNs;
	e.confidence = static_cast<float>(sample.confidence);
	// Same sizes: these copy without allocating.
	if (sample.landmarks && sample.landmarks->size() == e.landmarks.size())
		e.landmarks = *sample.landmarks;
	if (sample.encoding) {
		e.encoding.pose = sample.encoding->pose;
		if (sample.encoding->bs.size() == e.encoding.bs.size())
			e.encoding.bs = sample.encoding->bs;
		if (sample.encoding->ba.size() == e.encoding.ba.size())
			e.encoding.ba = sample.encoding->ba;
	}
	next_ = (next_ + 1) % entries_.size();
	count_ = std::min(count_ + 1, entries_.size());
	newestNs_ = std::max(newestNs_, sample.timestampNs);
	logged_.notify_all();
}

bool TrackLog::waitFor(int64_t timestampNs, int timeoutMs) const
{
	std::unique_lock lock(mutex_);
	return logged_.wait_for(lock, std::chrono::milliseconds(timeoutMs),
	                        [&] { return closed_ || newestNs_ >= timestampNs; });
}

void TrackLog::close()
{
	{
		std::lock_guard lock(mutex_);
		closed_ = true;
	}
	logged_.notify_all();
}

int64_t TrackLog::collect(std::span<const int64_t> frameTimes, FaceTrajectory &trajectory,
                          LandmarkTable &landmarks) const
{
	std::lock_guard lock(mutex_);
	const size_t n = entries_.size();
	const size_t oldest = (next_ + n - count_) % n;
	// Both run forward in time: a merge, matching each frame's time stamp to
	// the fit of the frame with that very stamp (the tee hands the recorder
	// and the tracker the same one).
	std::vector<const Entry *> matched(frameTimes.size(), nullptr);
	size_t k = 0;
	for (size_t f = 0; f < frameTimes.size(); ++f) {
		while (k < count_ && entries_[(oldest + k) % n].timestampNs < frameTimes[f])
			++k;
		if (k < count_ && entries_[(oldest + k) % n].timestampNs == frameTimes[f])
			matched[f] = &entries_[(oldest + k++) % n];
	}
	const size_t found = static_cast<size_t>(
	        std::count_if(matched.begin(), matched.end(), [](const Entry *e) { return e; }));
	const Entry &any = entries_.front();
	trajectory.modelFingerprint = fingerprint_;
	trajectory.resize(found, static_cast<int>(any.encoding.bs.size()),
	                  static_cast<int>(any.encoding.ba.size()));
	landmarks = {};
	landmarks.numPoints = points_;
	size_t row = 0;
	for (size_t f = 0; f < matched.size(); ++f) {
		const Entry *e = matched[f];
		if (!e)
			continue;
		trajectory.set(row++, static_cast<int64_t>(f), e->confidence, e->encoding);
		landmarks.frame.push_back(static_cast<int64_t>(f));
		landmarks.xy.insert(landmarks.xy.end(), e->landmarks.data(),
		                    e->landmarks.data() + e->landmarks.size());
		landmarks.confidence.push_back(e->confidence);
	}
	return static_cast<int64_t>(frameTimes.size() - found);
}

CodebookGrower::CodebookGrower(const fs::path &corpusDir, const FaceModel &model,
                               const TrackLog &log, const GrowerOptions &options)
        : corpusDir_(corpusDir), model_(model), log_(log), options_(options)
{}

Result<std::unique_ptr<CodebookGrower>> CodebookGrower::create(const fs::path &corpusDir,
                                                               const FaceModel &model,
                                                               const TrackLog &log,
                                                               const GrowerOptions &options)
{
	std::unique_ptr<CodebookGrower> g(new CodebookGrower(corpusDir, model, log, options));
	std::error_code ec;
	if (!options.codebook.empty() && fs::exists(options.codebook, ec)) {
		Result<Codebook> cb = Codebook::load(options.codebook);
		if (!cb)
			return cb.error();
		if (Status s = cb->checkModel(model, options.codebook.string()); !s)
			return s.error();
		g->codebook_ = std::make_unique<Codebook>(std::move(*cb));
	}
	Result<std::unique_ptr<ForcedAligner>> aligner = ForcedAligner::create(options.aligner);
	if (!aligner)
		return aligner.error();
	g->aligner_ = std::move(*aligner);
	g->thread_ = std::thread([p = g.get()] { p->loop(); });
	return g;
}

CodebookGrower::~CodebookGrower()
{
	finish();
	{
		std::lock_guard lock(mutex_);
		exit_ = true;
	}
	wake_.notify_all();
	if (thread_.joinable())
		thread_.join();
}

void CodebookGrower::add(const std::string &takeId)
{
	{
		std::lock_guard lock(mutex_);
		queue_.push_back(takeId);
	}
	wake_.notify_all();
}

std::optional<GrownTake> CodebookGrower::result()
{
	std::lock_guard lock(mutex_);
	if (done_.empty())
		return std::nullopt;
	GrownTake r = std::move(done_.front());
	done_.pop_front();
	return r;
}

void CodebookGrower::finish()
{
	std::unique_lock lock(mutex_);
	idle_.wait(lock, [this] { return queue_.empty() && !busy_; });
}

size_t CodebookGrower::pending() const
{
	std::lock_guard lock(mutex_);
	return queue_.size() + (busy_ ? 1 : 0);
}

void CodebookGrower::loop()
{
	for (;;) {
		std::string id;
		{
			std::unique_lock lock(mutex_);
			wake_.wait(lock, [this] { return exit_ || !queue_.empty(); });
			if (queue_.empty())
				return;
			id = std::move(queue_.front());
			queue_.pop_front();
			busy_ = true;
		}
		GrownTake r = grow(id);
		{
			std::lock_guard lock(mutex_);
			done_.push_back(std::move(r));
			busy_ = false;
		}
		idle_.notify_all();
	}
}

GrownTake CodebookGrower::grow(const std::string &id)
{
	const auto t0 = std::chrono::steady_clock::now();
	GrownTake r;
	r.id = id;
	auto failed = [&](const Error &e) {
		r.error = e.message();
		TH_LOG(CodebookGrower, Warning) << "take " << id << ": " << r.error;
		return r;
	};
	// A corpus of its own: the recorder goes on registering takes in its own.
	Result<Corpus> corpus = Corpus::open(corpusDir_);
	if (!corpus)
		return failed(corpus.error());
	const fs::path dir = corpus->takeDir(id);
	Result<std::vector<int64_t>> times = readFramesCsv(dir / corpus_file::kFrames);
	if (!times)
		return failed(times.error());
	r.frames = static_cast<int64_t>(times->size());

	// Section 4: the take in face space, from the live fits. The take was
	// committed as its last frame was captured; the tracker may not have
	// reached it yet.
	if (!times->empty() && !log_.waitFor(times->back(), 10'000))
		TH_LOG(CodebookGrower, Warning)
		        << "take " << id
		        << ": the tracker is 10 s behind; its last frames are missing";
	FaceTrajectory trajectory;
	LandmarkTable landmarks;
	r.missing = log_.collect(*times, trajectory, landmarks);
	if (trajectory.frames() == 0)
		return failed(Error{ ErrorCode::InvalidArgument,
		                     "the live tracker fitted none of its " +
		                             std::to_string(r.frames) + " frames" });
	trajectory.fps = corpus->info().fps;
	if (Status s = writeFaceTrajectory(dir / corpus_file::kTrackParams, trajectory); !s)
		return failed(s.error());
	if (Status s = writeLandmarksCsv(dir / corpus_file::kTrack, landmarks); !s)
		return failed(s.error());

	// The phones, as `align` labels them.
	Result<std::vector<Label>> labels = alignTake(*aligner_, *corpus, id);
	if (!labels)
		return failed(labels.error());
	r.labels = labels->size();
	if (Status s = writeHtkLabels(dir / options_.codebookOptions.labelsName, *labels); !s)
		return failed(s.error());

	if (!options_.codebook.empty()) {
		CodebookBuildReport report;
		const std::vector<std::string> ids{ id };
		if (!codebook_) {
			Result<Codebook> built = Codebook::build(*corpus, model_, ids,
			                                         options_.codebookOptions, &report);
			if (!built)
				return failed(built.error());
			codebook_ = std::make_unique<Codebook>(std::move(*built));
		} else if (Status s = codebook_->addTakes(*corpus, model_, ids,
		                                          options_.codebookOptions, &report);
		           !s) {
			return failed(s.error());
		}
		if (report.takesAdded == 0) {
			r.error = report.warnings.empty() ? "not added to the codebook"
			                                  : report.warnings.front();
			return r;
		}
		// Atomic: a reader (synth, another process) sees the old codebook or
		// the new one, never half of one.
		if (Status s = codebook_->save(options_.codebook); !s)
			return failed(s.error());
		r.inCodebook = true;
		r.codebookTakes = codebook_->takes().size();
		r.codebookSegments = codebook_->segments().size();
		for (Phone p : allPhones())
			r.observedPhones += codebook_->similarity().observed(p);
	}
	r.ok = true;
	r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	return r;
}

} // namespace th
