#include "synth/codebook.h"

// The codebook as an index of takes: building it, and appending takes all or
// nothing. What a take contributes is read in codebook_take.cpp, the file in
// codebook_file.cpp.

#include <cmath>
#include <optional>
#include <set>

#include "platform/log.h"
#include "platform/parallel.h"
#include "synth/codebook_take.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(Codebook)

Result<Codebook> Codebook::build(const Corpus &corpus, const FaceModel &model,
                                 const CodebookOptions &options, CodebookBuildReport *report)
{
	return build(corpus, model, corpus.info().takes, options, report);
}

Result<Codebook> Codebook::build(const Corpus &corpus, const FaceModel &model,
                                 std::span<const std::string> takeIds,
                                 const CodebookOptions &options, CodebookBuildReport *report)
{
	Codebook cb;
	cb.fingerprint_ = model.fingerprint();
	cb.fps_ = corpus.info().fps;
	cb.shapeParams_ = model.shape().numParams();
	cb.appearanceParams_ = model.appearance().numParams();
	const int dims = cb.dims();
	if (dims == 0)
		return Error{ ErrorCode::InvalidArgument,
			      "codebook: the face model has no parameters" };
	cb.modelVariances_.resize(dims);
	cb.modelVariances_.head(cb.shapeParams_) = model.shape().variances();
	cb.modelVariances_.tail(cb.appearanceParams_) =
	        model.appearance().variances().cast<double>();
	cb.sum_ = Eigen::VectorXd::Zero(dims);
	cb.sumSq_ = Eigen::VectorXd::Zero(dims);
	cb.samples_.resize(0, dims * kSimilaritySamples);
	// The (empty) matrix carries the options until the first recomputation.
	Result<SimilarityMatrix> empty =
	        SimilarityMatrix::compute({}, cb.samples_, cb.space(), options.similarity);
	if (!empty)
		return empty.error();
	cb.similarity_ = std::move(*empty);

	CodebookBuildReport local;
	CodebookBuildReport &rep = report ? *report : local;
	if (Status s = cb.addFrom(corpus, model, takeIds, options, &rep); !s)
		return s.error();
	if (cb.takes_.empty())
		return Error{ ErrorCode::InvalidArgument,
			      corpus.dir().string() + ": no take has both " + options.paramsName +
			              " and " + options.labelsName };
	return cb;
}

Status Codebook::addTakes(const Corpus &corpus, const FaceModel &model,
                          const CodebookOptions &options, CodebookBuildReport *report)
{
	return addTakes(corpus, model, corpus.info().takes, options, report);
}

Status Codebook::addTakes(const Corpus &corpus, const FaceModel &model,
                          std::span<const std::string> takeIds, const CodebookOptions &options,
                          CodebookBuildReport *report)
{
	if (Status s = checkModel(model, "codebook"); !s)
		return s;
	if (std::abs(corpus.info().fps - fps_) > 1e-9)
		return Error{ ErrorCode::InvalidArgument,
			      corpus.dir().string() + ": " + std::to_string(corpus.info().fps) +
			              " fps, the codebook's takes are at " + std::to_string(fps_) +
			              " fps" };
	CodebookBuildReport local;
	return addFrom(corpus, model, takeIds, options, report ? report : &local);
}

Status Codebook::addFrom(const Corpus &corpus, const FaceModel &model,
                         std::span<const std::string> takeIds, const CodebookOptions &options,
                         CodebookBuildReport *report)
{
	std::set<std::string> present;
	for (const CodebookTake &t : takes_)
		present.insert(t.id);
	std::vector<std::string> todo;
	for (const std::string &id : takeIds) {
		if (present.count(id)) {
			++report->takesAlreadyPresent;
			continue;
		}
		present.insert(id); // an id listed twice is added once
		todo.push_back(id);
	}

	// Reading and fitting are independent per take; one job each.
	std::vector<std::optional<Result<LoadedTake>>> loaded(todo.size());
	parallelFor(todo.size(), 0, [&](size_t i) {
		loaded[i] = loadCodebookTake(corpus, model, todo[i], options);
	});
	for (size_t i = 0; i < loaded.size(); ++i)
		if (!loaded[i]->ok())
			return loaded[i]->error().withContext("take " + todo[i]);

	// Everything read: append, then recompute the matrix from all observations.
	const Eigen::Index cols = dims() * kSimilaritySamples;
	Eigen::Index newRows = 0;
	for (auto &l : loaded)
		newRows += (*l)->samples.rows();
	Eigen::MatrixXd samples(samples_.rows() + newRows, cols);
	samples.topRows(samples_.rows()) = samples_;
	std::vector<Phone> phones;
	phones.reserve(segments_.size() + static_cast<size_t>(newRows));
	for (const PhoneSegment &s : segments_)
		phones.push_back(s.phone);
	std::vector<CodebookTake> takes = takes_;
	std::vector<PhoneSegment> segments = segments_;
	Eigen::VectorXd sum = sum_, sumSq = sumSq_;
	Eigen::Vector4d poseSum = poseSum_;
	int64_t statFrames = statFrames_;
	Eigen::Index row = samples_.rows();
	CodebookBuildReport rep;
	for (auto &l : loaded) {
		LoadedTake &t = **l;
		if (t.skip != LoadedTake::Skip::None) {
			TH_LOG(Codebook, Warning) << t.warning;
			rep.warnings.push_back(t.warning);
			rep.takesWithoutParams += t.skip == LoadedTake::Skip::NoParams;
			rep.takesWithoutLabels += t.skip == LoadedTake::Skip::NoLabels;
			rep.takesLost += t.skip == LoadedTake::Skip::Lost;
			continue;
		}
		const auto takeIndex = static_cast<int32_t>(takes.size());
		t.take.firstSegment = static_cast<int32_t>(segments.size());
		for (PhoneSegment &s : t.segments) {
			s.take = takeIndex;
			segments.push_back(s);
			phones.push_back(s.phone);
		}
		samples.middleRows(row, t.samples.rows()) = t.samples;
		row += t.samples.rows();
		sum += t.sum;
		sumSq += t.sumSq;
		poseSum += t.poseSum;
		statFrames += t.frames;
		takes.push_back(std::move(t.take));
		++rep.takesAdded;
		rep.segmentsAdded += static_cast<int>(t.segments.size());
		rep.labelsClamped += t.clamped;
		rep.framesDropped += t.dropped;
	}
	samples.conservativeResize(row, cols);

	std::swap(takes_, takes);
	std::swap(segments_, segments);
	std::swap(samples_, samples);
	std::swap(sum_, sum);
	std::swap(sumSq_, sumSq);
	std::swap(poseSum_, poseSum);
	std::swap(statFrames_, statFrames);
	if (Status s = recomputeSimilarity(similarity_.options()); !s) {
		// Cannot happen for data that passed the checks above; leave no half state.
		std::swap(takes_, takes);
		std::swap(segments_, segments);
		std::swap(samples_, samples);
		std::swap(sum_, sum);
		std::swap(sumSq_, sumSq);
		std::swap(poseSum_, poseSum);
		std::swap(statFrames_, statFrames);
		return s;
	}
	index();

	report->takesAdded += rep.takesAdded;
	report->takesWithoutParams += rep.takesWithoutParams;
	report->takesWithoutLabels += rep.takesWithoutLabels;
	report->takesLost += rep.takesLost;
	report->segmentsAdded += rep.segmentsAdded;
	report->labelsClamped += rep.labelsClamped;
	report->framesDropped += rep.framesDropped;
	report->warnings.insert(report->warnings.end(), rep.warnings.begin(), rep.warnings.end());
	return {};
}

ParameterSpace Codebook::space() const
{
	ParameterSpace s;
	s.shapeParams = shapeParams_;
	s.appearanceParams = appearanceParams_;
	s.modelVariances = modelVariances_;
	s.corpusStdDev = stdDev();
	return s;
}

Status Codebook::recomputeSimilarity(const SimilarityOptions &options)
{
	std::vector<Phone> phones;
	phones.reserve(segments_.size());
	for (const PhoneSegment &s : segments_)
		phones.push_back(s.phone);
	Result<SimilarityMatrix> m = SimilarityMatrix::compute(phones, samples_, space(), options);
	if (!m)
		return m.error();
	similarity_ = std::move(*m);
	return {};
}

Status Codebook::setSimilarityOptions(const SimilarityOptions &options)
{
	return recomputeSimilarity(options);
}

void Codebook::index()
{
	for (auto &v : byPhone_)
		v.clear();
	for (size_t i = 0; i < segments_.size(); ++i)
		byPhone_[static_cast<size_t>(phoneIndex(segments_[i].phone))].push_back(
		        static_cast<int32_t>(i));
}

Phone Codebook::contextPhone(size_t segment, int offset) const
{
	const PhoneSegment &s = segments_[segment];
	const CodebookTake &t = takes_[static_cast<size_t>(s.take)];
	const int64_t at = static_cast<int64_t>(s.index) + offset;
	if (at < 0 || at >= t.segmentCount)
		return Phone::Sil;
	return segments_[static_cast<size_t>(t.firstSegment + at)].phone;
}

SimilarityTransform Codebook::meanPose() const
{
	SimilarityTransform p;
	if (statFrames_ == 0)
		return p;
	const Eigen::Vector4d m = poseSum_ / static_cast<double>(statFrames_);
	p.a = m[0];
	p.b = m[1];
	p.tx = m[2];
	p.ty = m[3];
	return p;
}

Eigen::VectorXd Codebook::mean() const
{
	if (statFrames_ == 0)
		return Eigen::VectorXd::Zero(dims());
	return sum_ / static_cast<double>(statFrames_);
}

Eigen::VectorXd Codebook::stdDev() const
{
	if (statFrames_ == 0)
		return Eigen::VectorXd::Zero(dims());
	const double n = static_cast<double>(statFrames_);
	const Eigen::VectorXd m = sum_ / n;
	// Parameters are near zero-mean (PCA), so the sums lose little to cancellation.
	return (sumSq_ / n - m.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
}

Status Codebook::checkModel(const FaceModel &model, const std::string &path) const
{
	if (model.fingerprint() != fingerprint_ || model.shape().numParams() != shapeParams_ ||
	    model.appearance().numParams() != appearanceParams_)
		return Error{ ErrorCode::InvalidArgument,
			      path + ": made with another face model (fingerprint " +
			              std::to_string(fingerprint_) + ", this model's is " +
			              std::to_string(model.fingerprint()) + ")" };
	return {};
}

} // namespace th
