#include "synth/incremental_synthesiser.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "platform/log.h"
#include "synth/time_warp.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(IncrementalSynthesiser)

namespace {

// A hypothesis phone left with less than this after the frozen phones is a
// rounding of the boundary, not a phone: the next phone starts there instead.
constexpr double kMinFragment = 0.02;

// A hypothesis whose last phone ends this near the audio heard has not seen
// that phone's end (the recogniser's frames are 10 ms).
constexpr double kOpenEnd = 0.015;

// Frozen phones whose end lies this far before the smoothing window are
// forgotten (once the context no longer needs them).
constexpr double kForgetMargin = 0.1;

bool sameUnits(const std::vector<UnitChoice> &a, const std::vector<UnitChoice> &b)
{
	if (a.size() != b.size())
		return false;
	for (size_t i = 0; i < a.size(); ++i)
		if (a[i].segment != b[i].segment || std::abs(a[i].weight - b[i].weight) > 1e-9)
			return false;
	return true;
}

} // namespace

IncrementalSynthesiser::IncrementalSynthesiser(const Codebook &codebook, UnitSelector selector,
                                               const IncrementalSynthesisOptions &options,
                                               double fps)
        : codebook_(codebook), selector_(std::move(selector)), options_(options), fps_(fps),
          samplesPerFrame_(options.synthesis.smoothingHz > 0 ? options.synthesis.samplesPerFrame
                                                             : 1)
{
	// The phone being heard has no end yet: it is given its examples' mean
	// duration (or what was heard of it, when longer), so that its example is
	// not squeezed into the part heard so far.
	std::array<int, kPhoneCount> count{};
	for (const PhoneSegment &s : codebook.segments()) {
		const size_t i = static_cast<size_t>(phoneIndex(s.phone));
		meanDuration_[i] += s.duration();
		++count[i];
	}
	for (size_t i = 0; i < kPhoneCount; ++i)
		meanDuration_[i] = count[i] ? meanDuration_[i] / count[i] : 0.08;
}

Result<IncrementalSynthesiser>
IncrementalSynthesiser::create(const Codebook &codebook, const IncrementalSynthesisOptions &options)
{
	// The synthesiser's checks, for the same options.
	Result<Synthesiser> check = Synthesiser::create(codebook, options.synthesis);
	if (!check)
		return check.error().withContext("incremental synthesis");
	if (!(options.lagSeconds >= 0) || !std::isfinite(options.lagSeconds) ||
	    !(options.historySeconds >= 0) || !std::isfinite(options.historySeconds))
		return Error{ ErrorCode::InvalidArgument,
			      "incremental synthesis: the lag and the history must be finite and "
			      "not negative" };
	// Its selector too: built once, not a second time here.
	return IncrementalSynthesiser(codebook, check->selector(), options, check->fps());
}

void IncrementalSynthesiser::reset()
{
	heard_ = 0;
	nextFrame_ = firstEmitted_ = emittedCount_ = 0;
	plan_.clear();
	frozen_ = 0;
}

Status IncrementalSynthesiser::update(std::span<const Label> hypothesis, double heardSeconds)
{
	return advance(hypothesis, heardSeconds, false);
}

Status IncrementalSynthesiser::finish(std::span<const Label> phones, double heardSeconds)
{
	return advance(phones, heardSeconds, true);
}

Status IncrementalSynthesiser::advance(std::span<const Label> hypothesis, double heardSeconds,
                                       bool final)
{
	emittedCount_ = 0;
	if (!std::isfinite(heardSeconds) || heardSeconds < heard_ - 1e-9)
		return Error{ ErrorCode::InvalidArgument,
			      "incremental synthesis: the audio heard went from " +
			              std::to_string(heard_) + " s to " +
			              std::to_string(heardSeconds) + " s" };
	heard_ = std::max(heard_, heardSeconds);
	++stats_.updates;
	// The newest frame to emit: every frame lag behind the audio, or at the
	// end every frame before the utterance's end.
	const int64_t last = final ? framesFor(heard_, fps_) - 1
	                           : static_cast<int64_t>(std::floor(
	                                     (heard_ - options_.lagSeconds) * fps_ + 1e-9));
	if (Status s = planFrom(hypothesis, heard_, final); !s)
		return s;
	// Phones that end by the newest frame to emit are decided for good.
	const double horizon = final ? heard_ : static_cast<double>(last) / fps_;
	while (frozen_ < plan_.size() && plan_[frozen_].target.end <= horizon + 1e-9) {
		plan_[frozen_].frozen = true;
		++frozen_;
		++stats_.phonesFrozen;
	}
	emitUpTo(last);
	// Forget what neither the window nor Eq. (3)'s left context needs again.
	const double windowStart =
	        static_cast<double>(nextFrame_) / fps_ - options_.historySeconds - kForgetMargin;
	const size_t keep = static_cast<size_t>(options_.synthesis.context) + 1;
	size_t drop = 0;
	while (frozen_ - drop > keep && plan_[drop].target.end < windowStart)
		++drop;
	if (drop) {
		plan_.erase(plan_.begin(), plan_.begin() + static_cast<std::ptrdiff_t>(drop));
		frozen_ -= drop;
	}
	return {};
}

Status IncrementalSynthesiser::planFrom(std::span<const Label> hypothesis, double heardSeconds,
                                        bool final)
{
	// The look-ahead is planned anew; the old plan of it is kept to count
	// changes of mind.
	previous_.assign(
	        std::make_move_iterator(plan_.begin() + static_cast<std::ptrdiff_t>(frozen_)),
	        std::make_move_iterator(plan_.end()));
	plan_.resize(frozen_);
	const double decided = frozen_ ? plan_.back().target.end : 0.0;
	double at = decided; // where the next phone must start
	bool pullBack = false;
	auto append = [&](Phone p, double start, double end) {
		if (end <= start + 1e-9)
			return;
		if (plan_.size() > frozen_ && plan_.back().target.phone == p) {
			plan_.back().target.end = end; // a run of one phone is one phone
		} else {
			PlannedPhone pp;
			pp.target = { p, start, end, false };
			plan_.push_back(std::move(pp));
		}
		at = end;
	};
	for (size_t i = 0; i < hypothesis.size(); ++i) {
		const Label &l = hypothesis[i];
		Result<Phone> phone = phoneFromName(l.name);
		if (!phone)
			return Error{ ErrorCode::InvalidArgument,
				      "incremental synthesis: phone " + std::to_string(i + 1) +
				              " ('" + l.name + "') is not of the phone set" };
		double start = l.startSeconds(), end = l.endSeconds();
		if (end <= decided + 1e-9)
			continue; // behind the decided phones: settled already
		if (start < at - 1e-9 && plan_.size() == frozen_)
			start = at; // reaches back into the decided phones
		if (start < at - 1e-9)
			return Error{ ErrorCode::InvalidArgument,
				      "incremental synthesis: phone " + std::to_string(i + 1) +
				              " ('" + l.name +
				              "') starts before the one before it ends" };
		if (pullBack) {
			start = at;
			pullBack = false;
		}
		if (plan_.size() == frozen_ && start <= decided + 1e-9 &&
		    end - decided < kMinFragment && i + 1 < hypothesis.size()) {
			pullBack = true; // a sliver left over from a decided phone
			continue;
		}
		if (start > at + 1e-9)
			append(Phone::Sil, at, start); // a gap is silence
		append(*phone, start, end);
	}
	// Phones past the audio (from text, whose phones are known before they
	// are spoken) are kept; a hypothesis that stops short of the audio ends in
	// the phone being heard.
	if (heardSeconds > at + 1e-9) {
		if (plan_.size() > frozen_)
			plan_.back().target.end = heardSeconds;
		else
			append(Phone::Sil, at, heardSeconds);
	}
	if (!final && plan_.size() > frozen_ &&
	    plan_.back().target.end <= heardSeconds + kOpenEnd) {
		// The phone being heard: its end is not known yet. It goes on for as
		// long as such phones last, or it would be squeezed into what was
		// heard of it.
		TargetPhone &t = plan_.back().target;
		t.end = std::max(t.end,
		                 t.start + meanDuration_[static_cast<size_t>(phoneIndex(t.phone))]);
	}

	// Eq. (3) for every phone of the look-ahead, its left context from the
	// decided phones, its right context from the hypothesis.
	targets_.resize(plan_.size());
	for (size_t k = 0; k < plan_.size(); ++k)
		targets_[k] = plan_[k].target;
	size_t old = 0;
	for (size_t k = frozen_; k < plan_.size(); ++k) {
		PlannedPhone &p = plan_[k];
		selector_.select(targets_, k, options_.synthesis.units, p.units);
		p.source = selector_.standIn(p.target.phone);
		while (old < previous_.size() &&
		       previous_[old].target.start < p.target.start - 1e-9)
			++old;
		if (old < previous_.size() && previous_[old].target.phone == p.target.phone &&
		    std::abs(previous_[old].target.start - p.target.start) < 1e-9 &&
		    !sameUnits(previous_[old].units, p.units))
			++stats_.reselections;
	}
	return {};
}

void IncrementalSynthesiser::emitUpTo(int64_t last)
{
	const Eigen::Index dims = codebook_.dims();
	if (last < nextFrame_) {
		emittedCount_ = 0;
		return;
	}
	const int64_t k = samplesPerFrame_;
	const double rate = fps_ * static_cast<double>(k);
	// The window, at the fine rate: from historySeconds before the first frame
	// to emit to as far as the plan reaches (the newest audio, the phone being
	// heard to its expected end, or phones known ahead), but no further than
	// historySeconds past the last frame: the spline's free ends stay that far
	// from every frame emitted.
	const int64_t first = nextFrame_ * k;
	const int64_t reach = static_cast<int64_t>(std::ceil(options_.historySeconds * rate));
	const int64_t j0 = std::max<int64_t>(0, first - reach);
	const double planEnd = plan_.empty() ? heard_ : std::max(heard_, plan_.back().target.end);
	const int64_t j1 = std::max<int64_t>(
	        last * k,
	        std::min<int64_t>(last * k + reach, // the last sample before the plan's end
	                          static_cast<int64_t>(std::ceil(planEnd * rate - 1e-9)) - 1));
	const int64_t n = j1 - j0 + 1;
	if (window_.rows() < n || window_.cols() != dims)
		window_.resize(std::max<Eigen::Index>(n, window_.rows() * 3 / 2), dims);
	auto rows = window_.topRows(n);
	rows.setZero();
	times_.resize(static_cast<size_t>(n));
	for (int64_t j = 0; j < n; ++j)
		times_[static_cast<size_t>(j)] = static_cast<double>(j0 + j) / rate;
	weights_.assign(static_cast<size_t>(n), 1.0);
	const bool closure = options_.synthesis.closureWeight != 1.0;

	for (size_t p = 0; p < plan_.size(); ++p) {
		const PlannedPhone &pp = plan_[p];
		// Its samples: those from its start to the next phone's start; the
		// first phone takes any before it, the last any after it (held).
		const double from = p == 0 ? -1e300 : pp.target.start;
		const double to = p + 1 == plan_.size() ? 1e300 : plan_[p + 1].target.start;
		auto lo = std::lower_bound(times_.begin(), times_.end(), from - 1e-9);
		auto hi = std::lower_bound(times_.begin(), times_.end(), to - 1e-9);
		if (hi <= lo)
			continue;
		const int64_t a = lo - times_.begin(), b = hi - times_.begin();
		auto block = rows.middleRows(a, b - a);
		const std::span<const double> t(&*lo, static_cast<size_t>(b - a));
		for (const UnitChoice &u : pp.units)
			addWarpedUnit(codebook_, pp.target, u, t, block, sample_);
		if (closure && isBilabial(pp.target.phone))
			std::fill(weights_.begin() + a, weights_.begin() + b,
			          options_.synthesis.closureWeight);
	}
	if (options_.synthesis.smoothingHz > 0 && n >= 3 &&
	    spline_.configure(static_cast<int>(n), rate, options_.synthesis.smoothingHz,
	                      closure ? std::span<const double>(weights_)
	                              : std::span<const double>()))
		spline_.smoothColumns(rows);

	const int64_t count = last - nextFrame_ + 1;
	if (emitted_.rows() < count || emitted_.cols() != dims)
		emitted_.resize(std::max<Eigen::Index>(count, 8), dims);
	for (int64_t f = 0; f < count; ++f)
		emitted_.row(f) = rows.row((nextFrame_ + f) * k - j0);
	firstEmitted_ = nextFrame_;
	emittedCount_ = count;
	nextFrame_ = last + 1;
	stats_.framesEmitted += static_cast<uint64_t>(count);
}

} // namespace th
