#include "tracking/tracking_evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "capture/corpus.h"
#include "capture/corpus_layout.h"
#include "platform/correlation.h"
#include "platform/landmarks_csv.h"
#include "tracking/face_tracker.h"
#include "tracking/training_set.h"

namespace th {

double ErrorStats::mean() const
{
	double s = 0;
	for (double e : errors)
		s += e;
	return errors.empty() ? 0 : s / static_cast<double>(errors.size());
}

double ErrorStats::quantile(double q) const
{
	if (errors.empty())
		return 0;
	std::vector<double> v = errors;
	const size_t k =
	        std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
	std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
	return v[k];
}

double ErrorStats::max() const
{
	return errors.empty() ? 0 : *std::max_element(errors.begin(), errors.end());
}

double ErrorStats::shareAbove(double threshold) const
{
	size_t n = 0;
	for (double e : errors)
		n += e > threshold;
	return errors.empty() ? 0 : static_cast<double>(n) / static_cast<double>(errors.size());
}

double meanPointError(const double *a, const double *b, int points)
{
	double s = 0;
	for (int i = 0; i < points; ++i)
		s += std::hypot(a[2 * i] - b[2 * i], a[2 * i + 1] - b[2 * i + 1]);
	return s / points;
}

ConfidenceCalibration calibrateConfidence(const std::vector<double> &errors,
                                          const std::vector<double> &confidence, double threshold)
{
	ConfidenceCalibration c;
	const double nan = std::numeric_limits<double>::quiet_NaN();
	c.threshold = threshold;
	c.pearson = c.spearman = c.acceptedMean = c.acceptedMax = c.rejectedMean = nan;
	if (errors.size() != confidence.size())
		return c;
	c.pearson = pearsonCorrelation(confidence, errors);
	c.spearman = spearmanCorrelation(confidence, errors);
	double acc = 0, rej = 0;
	for (size_t i = 0; i < errors.size(); ++i) {
		if (confidence[i] >= threshold) {
			++c.accepted;
			acc += errors[i];
			c.acceptedMax =
			        c.accepted == 1 ? errors[i] : std::max(c.acceptedMax, errors[i]);
		} else {
			++c.rejected;
			rej += errors[i];
		}
	}
	if (c.accepted)
		c.acceptedMean = acc / static_cast<double>(c.accepted);
	if (c.rejected)
		c.rejectedMean = rej / static_cast<double>(c.rejected);
	return c;
}

ConstantOffset constantOffset(const std::vector<ShapeVector> &offsets)
{
	ConstantOffset c;
	if (offsets.empty())
		return c;
	ShapeVector mean = ShapeVector::Zero(offsets.front().size());
	for (const ShapeVector &o : offsets)
		mean += o;
	mean /= static_cast<double>(offsets.size());
	const int n = static_cast<int>(mean.size() / 2);
	if (n == 0)
		return c;
	c.mean = meanPointError(mean.data(), ShapeVector::Zero(mean.size()).eval().data(), n);
	for (const ShapeVector &o : offsets)
		c.errorWithout += meanPointError(o.data(), mean.data(), n);
	c.errorWithout /= static_cast<double>(offsets.size());
	return c;
}

namespace {

// The nearest shape the model makes to `truth` as the fitters see it: its pose
// and b_s, then b_s clamped to the model's limit (the reach figures). `model`
// is the shape model the tracker fits with (fittingShapeModel).
ShapeVector reachedShape(const ShapeModel &model, const ShapeVector &truth)
{
	Eigen::VectorXd bs;
	SimilarityTransform pose;
	model.project(truth, bs, pose);
	model.clampParams(bs);
	return model.instance(bs, pose);
}

} // namespace

Result<VideoEvaluation> evaluateVideoTracking(const std::string &videoUri,
                                              const AnnotatedFrames &truth,
                                              const VideoEvaluationOptions &options)
{
	if (truth.empty())
		return Error{ ErrorCode::InvalidArgument, videoUri + ": no annotated frames" };
	const int points = static_cast<int>(truth.begin()->second.size() / 2);
	for (int p : options.iod)
		if (p < 0 || p >= points)
			return Error{ ErrorCode::InvalidArgument,
				      "the inter-ocular points name point " + std::to_string(p) +
				              " of " + std::to_string(points) };
	Result<AnnotatedTrainingSet> chosen =
	        options.trainFrames.empty()
	                ? chooseAnnotatedTrainingSet(videoUri, truth, options.trainCount)
	                : annotatedTrainingSet(videoUri, truth, options.trainFrames);
	if (!chosen)
		return chosen.error();
	for (const fs::path &dir : options.add) {
		const size_t before = chosen->set.names.size();
		if (Status a = addLabellingFolder(chosen->set, dir, options.addScale); !a)
			return a.error();
		for (size_t i = before; i < chosen->set.names.size(); ++i) {
			const int64_t f =
			        trailingFrameNumber(fs::path(chosen->set.names[i]).stem());
			if (f >= 0)
				chosen->frames.insert(f);
		}
	}
	Result<FaceModel> model =
	        trainFaceModel(chosen->set, options.model, true, options.tracker.predictorRestart);
	if (!model)
		return model.error();
	chosen->set.images.clear();

	const int64_t lastScored = options.scoreTo >= 0
	                                   ? std::min(options.scoreTo, truth.rbegin()->first)
	                                   : truth.rbegin()->first;
	LandmarkTable marks;
	Result<TrackStats> stats =
	        trackSource(*model, videoUri, marks, nullptr, nullptr, lastScored, options.tracker);
	if (!stats)
		return stats.error();
	VideoEvaluation out{
		std::move(*model), std::move(chosen->frames), *stats, {}, {}, {}, {}, {}, {}, {}
	};
	const auto [a, b] = options.iod;
	std::vector<ShapeVector> offsets, reachOffsets;
	for (size_t r = 0; r < marks.rows(); ++r) {
		const int64_t f = marks.frame[r];
		auto it = truth.find(f);
		if (it == truth.end() || out.training.count(f) || f < options.scoreFrom ||
		    f > lastScored)
			continue;
		const ShapeVector &g = it->second;
		const double iod = std::hypot(g[2 * a] - g[2 * b], g[2 * a + 1] - g[2 * b + 1]);
		out.errors.errors.push_back(meanPointError(marks.row(r), g.data(), points) / iod);
		out.scoredFrames.push_back(f);
		out.confidence.push_back(marks.confidence.empty() ? 1.0 : marks.confidence[r]);
		const ShapeVector reached =
		        reachedShape(fittingShapeModel(out.model, options.tracker.algorithm), g);
		out.reach.errors.push_back(meanPointError(reached.data(), g.data(), points) / iod);
		offsets.push_back((Eigen::Map<const ShapeVector>(marks.row(r), 2 * points) - g) /
		                  iod);
		reachOffsets.push_back((reached - g) / iod);
	}
	out.offset = constantOffset(offsets);
	out.reachOffset = constantOffset(reachOffsets);
	if (out.errors.errors.empty())
		return Error{ ErrorCode::InvalidArgument,
			      videoUri + ": no annotated frame to score in " +
			              std::to_string(options.scoreFrom) + "-" +
			              std::to_string(lastScored) };
	out.calibration = calibrateConfidence(out.errors.errors, out.confidence,
	                                      TrackerOptions{}.minConfidence);
	return out;
}

namespace {

// The takes of a range, or an error naming what is wrong with it.
Result<std::vector<std::string>> takesIn(const std::vector<std::string> &takes,
                                         const TakeRange &range, const char *what)
{
	if (range.first < 1 || range.last < range.first ||
	    static_cast<size_t>(range.last) > takes.size())
		return Error{ ErrorCode::InvalidArgument,
			      std::string(what) + " takes " + std::to_string(range.first) + "-" +
			              std::to_string(range.last) + " are not within the corpus's " +
			              std::to_string(takes.size()) + " takes" };
	return std::vector<std::string>(takes.begin() + (range.first - 1),
	                                takes.begin() + range.last);
}

// Keeps in `worst` the point of `a` farthest from `b`, if farther than it holds.
void updateWorstPoint(const double *a, const double *b, int points, const std::string &take,
                      int64_t frame, WorstPoint &worst)
{
	for (int p = 0; p < points; ++p) {
		const double d = std::hypot(a[2 * p] - b[2 * p], a[2 * p + 1] - b[2 * p + 1]);
		if (d > worst.error)
			worst = { d, take, frame, p };
	}
}

} // namespace

Result<CorpusEvaluation> evaluateCorpusTracking(const fs::path &corpusDir,
                                                const CorpusEvaluationOptions &options)
{
	Result<Corpus> corpus = Corpus::open(corpusDir);
	if (!corpus)
		return corpus.error();
	const std::vector<std::string> &all = corpus->info().takes;
	std::vector<std::string> takes, held;
	if (options.scoreTakes.empty()) {
		if (options.holdout < 1 || static_cast<size_t>(options.holdout) >= all.size())
			return Error{
				ErrorCode::InvalidArgument,
				"holding out " + std::to_string(options.holdout) + " of " +
				        std::to_string(all.size()) +
				        " takes leaves none to train on (or holds none out)"
			};
		held.assign(all.end() - options.holdout, all.end());
	} else {
		Result<std::vector<std::string>> s = takesIn(all, options.scoreTakes, "scored");
		if (!s)
			return s.error();
		held = std::move(*s);
	}
	if (options.trainTakes.empty()) {
		for (const std::string &id : all)
			if (std::find(held.begin(), held.end(), id) == held.end())
				takes.push_back(id);
		if (takes.empty())
			return Error{ ErrorCode::InvalidArgument,
				      "the scored takes leave none to train on" };
	} else {
		Result<std::vector<std::string>> t = takesIn(all, options.trainTakes, "training");
		if (!t)
			return t.error();
		takes = std::move(*t);
		for (const std::string &id : takes)
			if (std::find(held.begin(), held.end(), id) != held.end())
				return Error{ ErrorCode::InvalidArgument,
					      "take " + id + " is both trained on and scored" };
	}

	std::vector<TakeFrame> frames;
	if (options.trainAt.empty()) {
		Result<std::vector<TakeFrame>> picked =
		        pickCorpusFrames(corpusDir, takes, options.trainCount);
		if (!picked)
			return picked.error();
		frames = std::move(*picked);
	} else {
		for (double f : options.trainAt)
			if (!(f >= 0 && f < 1))
				return Error{
					ErrorCode::InvalidArgument,
					"a training frame's place in its take must be in [0, 1), "
					"got " + std::to_string(f)
				};
		for (const std::string &id : takes) {
			Result<TakeInfo> info = corpus->readTake(id);
			if (!info)
				return info.error();
			for (double f : options.trainAt)
				frames.emplace_back(
				        id, static_cast<int64_t>(std::floor(
				                    f * static_cast<double>(info->frameCount))));
		}
	}
	Result<TrainingSet> set = loadCorpusFrames(corpusDir, frames);
	if (!set)
		return set.error();
	Result<FaceModel> model = trainFaceModel(*set, options.model, true);
	if (!model)
		return model.error();
	CorpusEvaluation out{ std::move(*model), set->names, {}, {}, {}, {}, {}, {} };
	for (const std::string &id : held) {
		Result<LandmarkTable> truth =
		        readLandmarksCsv(corpus->takeDir(id) / corpus_file::kLandmarks);
		if (!truth)
			return truth.error();
		LandmarkTable marks;
		Result<TrackStats> s =
		        trackSource(out.model, takeUri(corpusDir, id), marks, nullptr);
		if (!s)
			return s.error();
		out.stats.add(*s);
		if (marks.rows() != truth->rows() || marks.numPoints != truth->numPoints)
			return Error{ ErrorCode::Internal,
				      id + ": tracked and true landmarks do not line up" };
		ErrorStats &take = out.perTake[id];
		for (size_t r = 0; r < marks.rows(); ++r) {
			const double *a = marks.row(r), *b = truth->row(r);
			const int n = marks.numPoints;
			take.errors.push_back(meanPointError(a, b, n));
			updateWorstPoint(a, b, n, id, truth->frame[r], out.worstPoint);
			const ShapeVector reached = reachedShape(
			        fittingShapeModel(out.model, TrackerOptions{}.algorithm),
			        Eigen::Map<const ShapeVector>(b, 2 * n));
			out.reach.errors.push_back(meanPointError(reached.data(), b, n));
			updateWorstPoint(reached.data(), b, n, id, truth->frame[r],
			                 out.reachWorstPoint);
		}
		out.errors.errors.insert(out.errors.errors.end(), take.errors.begin(),
		                         take.errors.end());
	}
	return out;
}

} // namespace th
