#include "synth/codebook.h"

#include <cmath>
#include <cstdio>
#include <optional>
#include <set>

#include "platform/array_file.h"
#include "platform/htk_label.h"
#include "platform/log.h"
#include "platform/parallel.h"
#include "synth/take_curve.h"
#include "tracking/face_trajectory.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(Codebook)

namespace {

constexpr const char *kFormatName = "talkinghead-codebook";

std::string seconds(double s)
{
	char buf[32];
	std::snprintf(buf, sizeof(buf), "%.3f s", s);
	return buf;
}

// Everything one take contributes, read and checked before anything is added,
// so a failing take leaves the codebook as it was.
struct LoadedTake {
	enum class Skip { None, NoParams, NoLabels, Lost } skip = Skip::None;
	CodebookTake take;
	std::vector<PhoneSegment> segments; // take index filled in when appended
	Eigen::MatrixXd samples;            // segments x dims * kSimilaritySamples
	Eigen::VectorXd sum;
	Eigen::VectorXd sumSq;
	Eigen::Vector4d poseSum = Eigen::Vector4d::Zero();
	int64_t frames = 0;
	int clamped = 0;
	int dropped = 0;
	std::string warning;
};

Result<LoadedTake> loadTake(const Corpus &corpus, const FaceModel &model, const std::string &id,
                            const CodebookOptions &options)
{
	LoadedTake out;
	const fs::path dir = corpus.takeDir(id);
	const fs::path paramsPath = dir / options.paramsName;
	const fs::path labelsPath = dir / options.labelsName;
	std::error_code ec;
	if (!fs::exists(paramsPath, ec)) {
		out.skip = LoadedTake::Skip::NoParams;
		out.warning =
		        "take " + id + ": no " + options.paramsName + " (not tracked?), skipped";
		return out;
	}
	if (!fs::exists(labelsPath, ec)) {
		out.skip = LoadedTake::Skip::NoLabels;
		out.warning =
		        "take " + id + ": no " + options.labelsName + " (not aligned?), skipped";
		return out;
	}

	Result<TakeCurve> loaded =
	        loadTakeCurve(corpus, model, id, options.paramsName, options.minConfidence);
	if (!loaded)
		return loaded.error();
	if (loaded->values.rows() == 0) {
		out.skip = LoadedTake::Skip::Lost;
		out.warning = "take " + id + ": no frame of " + options.paramsName +
		              " has a tracking confidence of " +
		              std::to_string(options.minConfidence) +
		              " or more (the tracker lost the face throughout), skipped";
		return out;
	}
	out.dropped = loaded->dropped;
	out.sum = loaded->values.colwise().sum().transpose();
	out.sumSq = loaded->values.cwiseAbs2().colwise().sum().transpose();
	out.poseSum = loaded->pose.colwise().sum().transpose();
	out.frames = loaded->values.rows();
	const Eigen::Index dims = loaded->values.cols();
	const double tStart = loaded->start;
	const double tEnd = loaded->end;
	HermiteTrajectory *curve = &loaded->curve;

	Result<std::vector<Label>> labels = readHtkLabels(labelsPath);
	if (!labels)
		return labels.error();
	if (labels->empty())
		return Error{ ErrorCode::InvalidArgument, labelsPath.string() + ": no labels" };
	// The last frame is shown for one frame period, so a label may end up to one
	// frame after its timestamp (plus HTK's 100 ns rounding); the curve holds its
	// last value there. Anything later means labels and video do not belong together.
	const double frame = 1 / corpus.info().fps;
	const double slack = frame + 2e-7;
	for (size_t i = 0; i < labels->size(); ++i) {
		const Label &l = (*labels)[i];
		Result<Phone> phone = phoneFromName(l.name);
		if (!phone)
			return Error{ ErrorCode::InvalidArgument,
				      labelsPath.string() + ": label " + std::to_string(i + 1) +
				              " '" + l.name + "' is not a phone of the phone set" };
		const double start = l.startSeconds();
		const double end = l.endSeconds();
		if (end > tEnd + slack)
			return Error{ ErrorCode::InvalidArgument,
				      labelsPath.string() + ": label " + std::to_string(i + 1) +
				              " '" + l.name + "' ends at " + seconds(end) + ", " +
				              seconds(end - tEnd) + " after the last frame of " +
				              paramsPath.string() + " (" + seconds(tEnd) +
				              "), more than one frame" };
		if (start < tStart - slack && end <= tStart)
			TH_LOG(Codebook, Debug) << labelsPath.string() << ": label " << i + 1
			                        << " lies before the first frame";
		out.clamped += end > tEnd;
		PhoneSegment seg;
		seg.index = static_cast<int32_t>(i);
		seg.phone = *phone;
		seg.start = start;
		seg.end = end;
		out.segments.push_back(seg);
	}

	// Section 4.2: every observation sampled at five equidistant points over its
	// duration, kept so the matrix can be recomputed without rereading the take.
	constexpr int L = kSimilaritySamples;
	out.samples.resize(static_cast<Eigen::Index>(out.segments.size()), dims * L);
	HermiteTrajectory::Matrix five(L, dims);
	for (size_t s = 0; s < out.segments.size(); ++s) {
		const PhoneSegment &seg = out.segments[s];
		curve->sample(seg.start, seg.end, L,
		              std::span<double>(five.data(), static_cast<size_t>(five.size())));
		for (Eigen::Index k = 0; k < dims; ++k)
			for (Eigen::Index l = 0; l < L; ++l)
				out.samples(static_cast<Eigen::Index>(s), k * L + l) = five(l, k);
	}

	out.take.id = id;
	out.take.trajectory = std::move(loaded->curve);
	out.take.segmentCount = static_cast<int32_t>(out.segments.size());
	out.take.frames = out.frames;
	return out;
}

} // namespace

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
	parallelFor(todo.size(), 0,
	            [&](size_t i) { loaded[i] = loadTake(corpus, model, todo[i], options); });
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

Similarity Codebook::meanPose() const
{
	Similarity p;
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

// The file: the header names the model, the frame rate, the parameter counts,
// the take ids and the similarity options; the arrays hold the curves (nodes,
// values, tangents, concatenated over takes), the segments, the running
// statistics and the matrix (D, counts, v, w; S follows from D and gamma).
Status Codebook::save(const fs::path &path) const
{
	ArrayFileWriter w(kMagic, kVersion);
	nlohmann::json &m = w.meta();
	m["format"] = kFormatName;
	m["model_fingerprint"] = fingerprint_;
	m["fps"] = fps_;
	m["shape_params"] = shapeParams_;
	m["appearance_params"] = appearanceParams_;
	m["stat_frames"] = statFrames_;
	nlohmann::json ids = nlohmann::json::array();
	for (const CodebookTake &t : takes_)
		ids.push_back(t.id);
	m["takes"] = ids;
	const SimilarityOptions &so = similarity_.options();
	m["similarity"] = { { "units", parameterUnitsName(so.units) },
		            { "weight", parameterWeightName(so.weight) },
		            { "variability", variabilityWeightName(so.variability) },
		            { "gamma_option", so.gamma },
		            { "auto_gamma_quantile", so.autoGammaQuantile },
		            { "gamma", similarity_.gamma() } };

	const auto d = static_cast<int64_t>(dims());
	const auto nt = static_cast<int64_t>(takes_.size());
	std::vector<int32_t> nodes, frames;
	int64_t total = 0;
	for (const CodebookTake &t : takes_) {
		nodes.push_back(static_cast<int32_t>(t.trajectory.nodes()));
		frames.push_back(static_cast<int32_t>(t.frames));
		total += static_cast<int64_t>(t.trajectory.nodes());
	}
	std::vector<double> times, values, tangents;
	times.reserve(static_cast<size_t>(total));
	values.reserve(static_cast<size_t>(total * d));
	tangents.reserve(static_cast<size_t>(total * d));
	for (const CodebookTake &t : takes_) {
		const HermiteTrajectory &h = t.trajectory;
		times.insert(times.end(), h.times().begin(), h.times().end());
		values.insert(values.end(), h.values().data(),
		              h.values().data() + h.values().size());
		tangents.insert(tangents.end(), h.tangents().data(),
		                h.tangents().data() + h.tangents().size());
	}
	w.add("take_nodes", std::span<const int32_t>(nodes), { nt });
	w.add("take_frames", std::span<const int32_t>(frames), { nt });
	w.add("times", std::span<const double>(times), { total });
	w.add("values", std::span<const double>(values), { total, d });
	w.add("tangents", std::span<const double>(tangents), { total, d });

	const auto ns = static_cast<int64_t>(segments_.size());
	std::vector<int32_t> seg;
	std::vector<double> segTimes;
	seg.reserve(static_cast<size_t>(ns * 3));
	segTimes.reserve(static_cast<size_t>(ns * 2));
	for (const PhoneSegment &s : segments_) {
		seg.insert(seg.end(), { s.take, s.index, phoneIndex(s.phone) });
		segTimes.insert(segTimes.end(), { s.start, s.end });
	}
	w.add("segments", std::span<const int32_t>(seg), { ns, 3 });
	w.add("segment_times", std::span<const double>(segTimes), { ns, 2 });

	w.add("model_variances",
	      std::span<const double>(modelVariances_.data(), static_cast<size_t>(d)), { d });
	w.add("sum", std::span<const double>(sum_.data(), static_cast<size_t>(d)), { d });
	w.add("sum_sq", std::span<const double>(sumSq_.data(), static_cast<size_t>(d)), { d });
	w.add("pose_sum", std::span<const double>(poseSum_.data(), 4), { 4 });

	const Eigen::MatrixXd &dist = similarity_.distances(); // symmetric: layout is moot
	w.add("distances", std::span<const double>(dist.data(), static_cast<size_t>(dist.size())),
	      { kPhoneCount, kPhoneCount });
	std::vector<int32_t> counts(similarity_.counts().begin(), similarity_.counts().end());
	w.add("counts", std::span<const int32_t>(counts), { kPhoneCount });
	w.add("variability", std::span<const double>(similarity_.variability().data(), kPhoneCount),
	      { kPhoneCount });
	w.add("weights",
	      std::span<const double>(similarity_.weights().data(),
	                              static_cast<size_t>(similarity_.weights().size())),
	      { d });
	return w.write(path);
}

Result<Codebook> Codebook::load(const fs::path &path)
{
	Result<ArrayFileReader> r = ArrayFileReader::open(path, kMagic, kVersion);
	if (!r)
		return r.error();
	Codebook cb;
	std::vector<std::string> ids;
	SimilarityOptions so;
	double gamma = 0;
	try {
		const nlohmann::json &m = r->meta();
		if (m.at("format").get<std::string>() != kFormatName)
			return r->fault("not a codebook");
		cb.fingerprint_ = m.at("model_fingerprint").get<uint32_t>();
		cb.fps_ = m.at("fps").get<double>();
		cb.shapeParams_ = m.at("shape_params").get<int>();
		cb.appearanceParams_ = m.at("appearance_params").get<int>();
		cb.statFrames_ = m.at("stat_frames").get<int64_t>();
		ids = m.at("takes").get<std::vector<std::string>>();
		const nlohmann::json &s = m.at("similarity");
		Result<ParameterUnits> u = parseParameterUnits(s.at("units").get<std::string>());
		Result<ParameterWeight> w = parseParameterWeight(s.at("weight").get<std::string>());
		Result<VariabilityWeight> v =
		        parseVariabilityWeight(s.at("variability").get<std::string>());
		if (!u || !w || !v)
			return r->fault("unknown similarity options");
		so.units = *u;
		so.weight = *w;
		so.variability = *v;
		so.gamma = s.at("gamma_option").get<double>();
		so.autoGammaQuantile = s.at("auto_gamma_quantile").get<double>();
		gamma = s.at("gamma").get<double>();
	} catch (const nlohmann::json::exception &e) {
		return r->fault(std::string("malformed header: ") + e.what());
	}
	if (cb.shapeParams_ < 0 || cb.appearanceParams_ < 0 || cb.dims() == 0 ||
	    cb.dims() > 100000 || !(cb.fps_ > 0) || !std::isfinite(cb.fps_) || cb.statFrames_ < 0)
		return r->fault("implausible parameter counts, frame rate or frame count");
	const auto d = static_cast<int64_t>(cb.dims());
	const auto nt = static_cast<int64_t>(ids.size());

	using RowMajor = HermiteTrajectory::Matrix;
	std::vector<int64_t> shape{ nt };
	Result<std::vector<int32_t>> nodes = r->i32("take_nodes", shape);
	if (!nodes)
		return nodes.error();
	shape = { nt };
	Result<std::vector<int32_t>> frames = r->i32("take_frames", shape);
	if (!frames)
		return frames.error();
	int64_t total = 0;
	for (int32_t n : *nodes) {
		if (n < 1)
			return r->fault("a take without nodes");
		total += n;
	}
	shape = { total };
	Result<std::vector<double>> times = r->f64("times", shape);
	if (!times)
		return times.error();
	shape = { total, d };
	Result<std::vector<double>> values = r->f64("values", shape);
	if (!values)
		return values.error();
	shape = { total, d };
	Result<std::vector<double>> tangents = r->f64("tangents", shape);
	if (!tangents)
		return tangents.error();
	shape = { -1, 3 };
	Result<std::vector<int32_t>> seg = r->i32("segments", shape);
	if (!seg)
		return seg.error();
	const int64_t ns = shape[0];
	shape = { ns, 2 };
	Result<std::vector<double>> segTimes = r->f64("segment_times", shape);
	if (!segTimes)
		return segTimes.error();
	auto vec = [&](const char *name, int64_t n, Eigen::VectorXd &out) -> Status {
		std::vector<int64_t> s{ n };
		Result<std::vector<double>> v = r->f64(name, s);
		if (!v)
			return v.error();
		out = Eigen::Map<Eigen::VectorXd>(v->data(), n);
		return {};
	};
	Eigen::VectorXd poseSum, variability, weights;
	Status st = vec("model_variances", d, cb.modelVariances_);
	if (st)
		st = vec("sum", d, cb.sum_);
	if (st)
		st = vec("sum_sq", d, cb.sumSq_);
	if (st)
		st = vec("pose_sum", 4, poseSum);
	if (st)
		st = vec("variability", kPhoneCount, variability);
	if (st)
		st = vec("weights", d, weights);
	if (!st)
		return st.error();
	cb.poseSum_ = poseSum;
	if (!(cb.modelVariances_.array() > 0).all() || !cb.modelVariances_.allFinite() ||
	    !cb.sum_.allFinite() || !cb.sumSq_.allFinite() || !cb.poseSum_.allFinite())
		return r->fault("non-finite statistics or non-positive model variances");
	shape = { kPhoneCount, kPhoneCount };
	Result<std::vector<double>> dist = r->f64("distances", shape);
	if (!dist)
		return dist.error();
	shape = { kPhoneCount };
	Result<std::vector<int32_t>> counts = r->i32("counts", shape);
	if (!counts)
		return counts.error();

	// Curves.
	size_t at = 0;
	std::set<std::string> seen;
	for (int64_t t = 0; t < nt; ++t) {
		const auto n = static_cast<size_t>((*nodes)[static_cast<size_t>(t)]);
		CodebookTake take;
		take.id = ids[static_cast<size_t>(t)];
		if (!isValidTakeId(take.id) || !seen.insert(take.id).second)
			return r->fault("take id '" + take.id + "' is invalid or repeated");
		take.frames = (*frames)[static_cast<size_t>(t)];
		if (take.frames < static_cast<int64_t>(n))
			return r->fault("take " + take.id + " has more nodes than frames");
		std::vector<double> tt(times->begin() + static_cast<std::ptrdiff_t>(at),
		                       times->begin() + static_cast<std::ptrdiff_t>(at + n));
		const auto rows = static_cast<Eigen::Index>(n);
		RowMajor v = Eigen::Map<const RowMajor>(
		        values->data() + at * static_cast<size_t>(d), rows, d);
		RowMajor g = Eigen::Map<const RowMajor>(
		        tangents->data() + at * static_cast<size_t>(d), rows, d);
		Result<HermiteTrajectory> h =
		        HermiteTrajectory::fromNodes(std::move(tt), std::move(v), std::move(g));
		if (!h)
			return r->fault("take " + take.id + ": " + h.error().message());
		take.trajectory = std::move(*h);
		cb.takes_.push_back(std::move(take));
		at += n;
	}

	// Segments: per take, contiguous and numbered 0, 1, 2, ...
	for (int64_t i = 0; i < ns; ++i) {
		PhoneSegment s;
		s.take = (*seg)[static_cast<size_t>(i * 3)];
		s.index = (*seg)[static_cast<size_t>(i * 3 + 1)];
		const int p = (*seg)[static_cast<size_t>(i * 3 + 2)];
		s.start = (*segTimes)[static_cast<size_t>(i * 2)];
		s.end = (*segTimes)[static_cast<size_t>(i * 2 + 1)];
		Result<Phone> phone = phoneAt(p);
		if (!phone || s.take < 0 || s.take >= nt || !std::isfinite(s.start) ||
		    !std::isfinite(s.end) || !(s.end > s.start))
			return r->fault("segment " + std::to_string(i) + " is invalid");
		s.phone = *phone;
		CodebookTake &t = cb.takes_[static_cast<size_t>(s.take)];
		if (t.segmentCount == 0)
			t.firstSegment = static_cast<int32_t>(i);
		if (s.index != t.segmentCount || t.firstSegment + t.segmentCount != i)
			return r->fault("segment " + std::to_string(i) + " is out of order");
		++t.segmentCount;
		cb.segments_.push_back(s);
	}
	for (const CodebookTake &t : cb.takes_)
		if (t.segmentCount == 0)
			return r->fault("take " + t.id + " has no segments");

	Eigen::MatrixXd distances =
	        Eigen::Map<Eigen::MatrixXd>(dist->data(), kPhoneCount, kPhoneCount);
	std::vector<int> c(counts->begin(), counts->end());
	std::array<int, kPhoneCount> fromSegments{};
	for (const PhoneSegment &s : cb.segments_)
		++fromSegments[static_cast<size_t>(phoneIndex(s.phone))];
	for (int p = 0; p < kPhoneCount; ++p)
		if (c[static_cast<size_t>(p)] != fromSegments[static_cast<size_t>(p)])
			return r->fault("observation counts do not match the segments");
	Result<SimilarityMatrix> sm =
	        SimilarityMatrix::restore(distances, c, variability, weights, gamma, so);
	if (!sm)
		return r->fault(sm.error().message());
	cb.similarity_ = std::move(*sm);

	// The five samples of every observation, from the stored curves, for addTakes.
	constexpr int L = kSimilaritySamples;
	cb.samples_.resize(ns, d * L);
	RowMajor five(L, d);
	for (int64_t i = 0; i < ns; ++i) {
		const PhoneSegment &s = cb.segments_[static_cast<size_t>(i)];
		cb.takes_[static_cast<size_t>(s.take)].trajectory.sample(
		        s.start, s.end, L,
		        std::span<double>(five.data(), static_cast<size_t>(five.size())));
		for (Eigen::Index k = 0; k < d; ++k)
			for (Eigen::Index l = 0; l < L; ++l)
				cb.samples_(i, k * L + l) = five(l, k);
	}
	cb.index();
	return cb;
}

} // namespace th
