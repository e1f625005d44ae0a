#include "synth/synthesis_baselines.h"

#include <algorithm>
#include <cmath>

namespace th {

namespace {

Result<double> frameRate(const Codebook &codebook, double fps)
{
	const double rate = fps > 0 ? fps : codebook.fps();
	if (!(rate > 0) || !std::isfinite(rate))
		return Error{ ErrorCode::InvalidArgument,
			      "baseline: no frame rate (is the codebook empty?)" };
	if (codebook.segments().empty())
		return Error{ ErrorCode::InvalidArgument,
			      "baseline: the codebook has no segments" };
	return rate;
}

} // namespace

Result<PhoneMeanBaseline> PhoneMeanBaseline::create(const Codebook &codebook, double fps)
{
	Result<double> rate = frameRate(codebook, fps);
	if (!rate)
		return rate.error();
	// The stand-ins for unobserved phones are the unit selector's.
	Result<UnitSelector> selector = UnitSelector::create(codebook, 0);
	if (!selector)
		return selector.error();
	PhoneMeanBaseline b(codebook, *rate);
	const Eigen::MatrixXd &samples = codebook.observationSamples();
	const int dims = codebook.dims();
	std::array<Eigen::MatrixXd, kPhoneCount> observed;
	for (Phone p : allPhones()) {
		std::span<const int32_t> segs = codebook.segmentsOf(p);
		if (segs.empty())
			continue;
		Eigen::VectorXd sum = Eigen::VectorXd::Zero(samples.cols());
		for (int32_t s : segs)
			sum += samples.row(s).transpose();
		sum /= static_cast<double>(segs.size());
		// Parameter-major: column k * 5 + l of a row is parameter k at sample l.
		observed[static_cast<size_t>(phoneIndex(p))] =
		        Eigen::Map<const Eigen::MatrixXd>(sum.data(), kSimilaritySamples, dims)
		                .transpose();
	}
	for (Phone p : allPhones())
		b.means_[static_cast<size_t>(phoneIndex(p))] =
		        observed[static_cast<size_t>(phoneIndex(selector->standIn(p)))];
	return b;
}

Status PhoneMeanBaseline::synthesise(std::span<const Label> phones, Synthesis &out,
                                     int64_t frameCount)
{
	Status begun = beginSynthesis(codebook_, phones, fps_, frameCount, targets_, out);
	if (!begun)
		return begun;
	const int64_t frames = static_cast<int64_t>(out.frames());
	for (SynthesisedPhone &p : out.phones) {
		const Eigen::MatrixXd &m = mean(p.target.phone);
		const int64_t first = std::clamp<int64_t>(p.frames.first, 0, frames);
		const int64_t last = std::clamp<int64_t>(p.frames.last, first, frames);
		for (int64_t f = first; f < last; ++f) {
			const double t = out.times[static_cast<size_t>(f)];
			const double u =
			        std::clamp((t - p.target.start) / p.target.duration(), 0.0, 1.0);
			const double x = u * (kSimilaritySamples - 1);
			const int l = std::min(static_cast<int>(x), kSimilaritySamples - 2);
			const double a = x - l;
			out.params.row(f) = ((1 - a) * m.col(l) + a * m.col(l + 1)).transpose();
		}
	}
	return {};
}

Result<SingleUnitBaseline> SingleUnitBaseline::create(const Codebook &codebook, int context,
                                                      double fps)
{
	Result<double> rate = frameRate(codebook, fps);
	if (!rate)
		return rate.error();
	Result<UnitSelector> selector = UnitSelector::create(codebook, context);
	if (!selector)
		return selector.error();
	return SingleUnitBaseline(std::move(*selector), *rate);
}

Status SingleUnitBaseline::synthesise(std::span<const Label> phones, Synthesis &out,
                                      int64_t frameCount)
{
	Status begun =
	        beginSynthesis(selector_.codebook(), phones, fps_, frameCount, targets_, out);
	if (!begun)
		return begun;
	for (size_t k = 0; k < targets_.size(); ++k) {
		selector_.select(targets_, k, 1, choices_);
		SynthesisedPhone &p = out.phones[k];
		p.source = selector_.standIn(p.target.phone);
		p.firstUnit = static_cast<uint32_t>(out.units.size());
		p.unitCount = 1;
		UnitChoice c = choices_.front();
		c.weight = 1;
		out.units.push_back(c);
	}
	renderUnits(selector_.codebook(), out, sample_);
	return {};
}

} // namespace th
