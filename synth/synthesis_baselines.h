#pragma once

// Two baselines the synthesiser is measured against (`talkinghead eval synth`),
// each producing a Synthesis like the synthesiser's:
//
// - PhoneMeanBaseline: context-free. Every phone is its mean trajectory over the
//   codebook (the five-point means P^i of Section 4.2, interpolated linearly over
//   the phone's duration), concatenated and sampled at the frame rate; nothing
//   depends on the neighbours, nothing is smoothed.
// - SingleUnitBaseline: the best example by Eq. (3) alone, time-warped and
//   concatenated as the synthesiser does, without blending n examples and without
//   the smoothing spline: what those two steps add.

#include <span>
#include <vector>

#include <Eigen/Core>

#include "platform/error.h"
#include "platform/htk_label.h"
#include "synth/codebook.h"
#include "synth/synthesiser.h"
#include "synth/unit_selection.h"

namespace th {

class PhoneMeanBaseline
{
public:
	// InvalidArgument for a codebook without segments or frame rate (fps <= 0:
	// the codebook's).
	static Result<PhoneMeanBaseline> create(const Codebook &codebook, double fps = 0);

	// The mean of phone p: dims x kSimilaritySamples (column l at l / 4 of the way
	// through the phone). A phone without examples uses its stand-in's.
	const Eigen::MatrixXd &mean(Phone p) const
	{
		return means_[static_cast<size_t>(phoneIndex(p))];
	}

	Status synthesise(std::span<const Label> phones, Synthesis &out, int64_t frameCount = 0);

private:
	PhoneMeanBaseline(const Codebook &codebook, double fps) : codebook_(codebook), fps_(fps) {}

	const Codebook &codebook_;
	double fps_;
	std::array<Eigen::MatrixXd, kPhoneCount> means_;
	std::vector<TargetPhone> targets_;
};

class SingleUnitBaseline
{
public:
	// As Synthesiser::create (context width C of Eq. 3; fps <= 0: the codebook's).
	static Result<SingleUnitBaseline> create(const Codebook &codebook, int context = 1,
	                                         double fps = 0);

	Status synthesise(std::span<const Label> phones, Synthesis &out, int64_t frameCount = 0);

private:
	SingleUnitBaseline(UnitSelector selector, double fps)
	        : selector_(std::move(selector)), fps_(fps)
	{}

	UnitSelector selector_;
	double fps_;
	std::vector<TargetPhone> targets_;
	std::vector<UnitChoice> choices_;
	std::vector<double> sample_;
};

} // namespace th
