#include "synth/synthesiser.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(Synthesiser)

void addWarpedUnit(const Codebook &codebook, const TargetPhone &target, const UnitChoice &unit,
                   std::span<const double> times, Eigen::Ref<Eigen::MatrixXd> rows,
                   std::vector<double> &sample)
{
	const Eigen::Index dims = rows.cols();
	sample.resize(static_cast<size_t>(dims));
	const std::span<double> s(sample.data(), sample.size());
	const PhoneSegment &seg = codebook.segments()[static_cast<size_t>(unit.segment)];
	const HermiteTrajectory &curve = codebook.trajectory(static_cast<size_t>(seg.take));
	// Section 5: the example "temporally warped to the desired duration".
	Result<TimeWarp> warp = TimeWarp::create(target.start, target.end, seg.start, seg.end);
	if (!warp) // a segment without duration: its start stands for it
		warp = TimeWarp::create(target.start, target.end, seg.start, seg.start + 1e-9);
	if (!warp) // a target without duration: its example's start
		warp = TimeWarp::create(target.start, target.start + 1e-9, seg.start,
		                        seg.start + 1e-9);
	for (size_t i = 0; i < times.size(); ++i) {
		// Times past the phone's end (the last phone held) take its end.
		const double t = std::min(times[i], target.end);
		curve.evaluate(std::clamp(warp->source(t), seg.start, seg.end), s);
		for (Eigen::Index d = 0; d < dims; ++d)
			rows(static_cast<Eigen::Index>(i), d) +=
			        unit.weight * sample[static_cast<size_t>(d)];
	}
}

void renderUnits(const Codebook &codebook, Synthesis &out, std::vector<double> &sample)
{
	const int64_t frames = static_cast<int64_t>(out.frames());
	for (const SynthesisedPhone &p : out.phones) {
		const int64_t first = std::clamp<int64_t>(p.frames.first, 0, frames);
		const int64_t last = std::clamp<int64_t>(p.frames.last, first, frames);
		if (last == first)
			continue;
		auto rows = out.params.middleRows(first, last - first);
		rows.setZero();
		const std::span<const double> times(out.times.data() + first,
		                                    static_cast<size_t>(last - first));
		for (uint32_t u = p.firstUnit; u < p.firstUnit + p.unitCount; ++u)
			addWarpedUnit(codebook, p.target, out.units[u], times, rows, sample);
	}
}

Status beginSynthesis(const Codebook &codebook, std::span<const Label> labels, double fps,
                      int64_t frameCount, std::vector<TargetPhone> &targets, Synthesis &out)
{
	if (frameCount < 0)
		return Error{ ErrorCode::InvalidArgument, "synthesis: a negative frame count (" +
			                                          std::to_string(frameCount) +
			                                          ")" };
	if (!(fps > 0) || !std::isfinite(fps))
		return Error{ ErrorCode::InvalidArgument,
			      "synthesis: the frame rate must be positive, got " +
			              std::to_string(fps) };
	Result<std::vector<TargetPhone>> t = targetPhones(labels);
	if (!t)
		return t.error();
	targets = std::move(*t);
	layoutSynthesis(codebook, targets, fps,
	                frameCount > 0 ? frameCount : framesFor(targets.back().end, fps), out);
	return {};
}

void layoutSynthesis(const Codebook &codebook, std::span<const TargetPhone> targets, double fps,
                     int64_t frames, Synthesis &out)
{
	out.fps = fps;
	out.shapeParams = codebook.shapeParams();
	out.appearanceParams = codebook.appearanceParams();
	out.times.resize(static_cast<size_t>(frames));
	for (int64_t f = 0; f < frames; ++f)
		out.times[static_cast<size_t>(f)] = static_cast<double>(f) / fps;
	out.params.resize(frames, codebook.dims());
	out.params.setZero();
	out.units.clear();
	out.phones.resize(targets.size());
	for (size_t k = 0; k < targets.size(); ++k) {
		SynthesisedPhone &p = out.phones[k];
		p = SynthesisedPhone{};
		p.target = targets[k];
		p.source = targets[k].phone;
		p.frames = framesIn(targets[k].start, targets[k].end, fps);
	}
	out.phones.back().frames.last = std::max(out.phones.back().frames.last, frames);
}

Synthesiser::Synthesiser(UnitSelector selector, const SynthesisOptions &options, double fps)
        : selector_(std::move(selector)), options_(options), fps_(fps)
{}

Result<Synthesiser> Synthesiser::create(const Codebook &codebook, const SynthesisOptions &options)
{
	if (options.units < 1)
		return Error{ ErrorCode::InvalidArgument,
			      "synthesiser: at least one example per phone is needed, got " +
			              std::to_string(options.units) };
	if (options.samplesPerFrame < 1 || options.samplesPerFrame > 16)
		return Error{ ErrorCode::InvalidArgument,
			      "synthesiser: samples per frame must be 1 to 16, got " +
			              std::to_string(options.samplesPerFrame) };
	if (!(options.closureWeight > 0) || !std::isfinite(options.closureWeight))
		return Error{ ErrorCode::InvalidArgument,
			      "synthesiser: the closure weight must be positive and finite, got " +
			              std::to_string(options.closureWeight) };
	if (!std::isfinite(options.smoothingHz) || !std::isfinite(options.fps))
		return Error{ ErrorCode::InvalidArgument,
			      "synthesiser: the smoothing cut-off and frame rate must be finite" };
	const double fps = options.fps > 0 ? options.fps : codebook.fps();
	if (!(fps > 0))
		return Error{ ErrorCode::InvalidArgument,
			      "synthesiser: the codebook has no frame rate (is it empty?)" };
	Result<UnitSelector> selector = UnitSelector::create(codebook, options.context);
	if (!selector)
		return selector.error().withContext("synthesiser");
	return Synthesiser(std::move(*selector), options, fps);
}

Status Synthesiser::synthesise(std::span<const Label> labels, Synthesis &out, int64_t frameCount)
{
	Status begun = beginSynthesis(codebook(), labels, fps_, frameCount, targets_, out);
	if (!begun)
		return begun;
	out.units.reserve(targets_.size() * static_cast<size_t>(options_.units));
	for (size_t k = 0; k < targets_.size(); ++k) {
		SynthesisedPhone &p = out.phones[k];
		selector_.select(targets_, k, options_.units, choices_);
		p.source = selector_.standIn(p.target.phone);
		p.firstUnit = static_cast<uint32_t>(out.units.size());
		p.unitCount = static_cast<uint32_t>(choices_.size());
		out.units.insert(out.units.end(), choices_.begin(), choices_.end());
		if (p.source != p.target.phone)
			TH_LOG(Synthesiser, Warning)
			        << "the codebook has no /" << phoneName(p.target.phone) << "/: /"
			        << phoneName(p.source) << "/ stands in for it at " << p.target.start
			        << " s";
	}

	// Section 5: "smoothing splines [10] are fitted through the model parameters to
	// ensure a smooth transition between synthesis units".
	const int64_t frames = static_cast<int64_t>(out.frames());
	const bool smooth = options_.smoothingHz > 0 && frames >= 3;
	const int64_t k = smooth ? options_.samplesPerFrame : 1;
	// Sampled k times a frame, smoothed at that rate with the same cut-off in Hz,
	// and thinned to the frames: sample f k is frame f's time.
	Synthesis &sampled = k == 1 ? out : fine_;
	if (k > 1) {
		layoutSynthesis(codebook(), targets_, fps_ * static_cast<double>(k), frames * k,
		                fine_);
		fine_.units.assign(out.units.begin(), out.units.end());
		for (size_t i = 0; i < out.phones.size(); ++i) {
			fine_.phones[i].source = out.phones[i].source;
			fine_.phones[i].firstUnit = out.phones[i].firstUnit;
			fine_.phones[i].unitCount = out.phones[i].unitCount;
		}
	}
	renderUnits(codebook(), sampled, sample_);
	if (!smooth)
		return {};
	const int64_t n = static_cast<int64_t>(sampled.frames());
	weights_.clear();
	if (options_.closureWeight != 1.0) {
		// The samples where the lips must meet hold the curve more firmly.
		weights_.assign(static_cast<size_t>(n), 1.0);
		for (const SynthesisedPhone &p : sampled.phones)
			if (isBilabial(p.target.phone))
				for (int64_t f = std::max<int64_t>(p.frames.first, 0);
				     f < std::min(p.frames.last, n); ++f)
					weights_[static_cast<size_t>(f)] = options_.closureWeight;
	}
	Status s =
	        spline_.configure(static_cast<int>(n), sampled.fps, options_.smoothingHz, weights_);
	if (!s)
		return s;
	spline_.smoothColumns(sampled.params);
	if (k > 1)
		for (int64_t f = 0; f < frames; ++f)
			out.params.row(f) = fine_.params.row(f * k);
	return {};
}

Result<Synthesis> Synthesiser::synthesise(std::span<const Label> phones, int64_t frameCount)
{
	Synthesis out;
	Status s = synthesise(phones, out, frameCount);
	if (!s)
		return s.error();
	return out;
}

} // namespace th
