#include "synth/codebook.h"

// The codebook's file (Codebook::save and Codebook::load): an array file
// (platform/array_file.h) whose header names the format, the model and the
// options, and whose arrays hold the curves, segments, statistics and matrix.

#include <set>

#include <nlohmann/json.hpp>

#include "platform/array_file.h"

namespace th {

namespace {

constexpr const char *kFormatName = "talkinghead-codebook";

} // namespace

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
