#pragma once

// Unit selection (Section 5): for each phone to synthesise, the n codebook
// examples of that phone in the most similar contexts by Eq. (3),
//
//     s_j = sum_{i=1..C} S_{l_i j} / (i + 1) + sum_{i=1..C} S_{r_i j} / (i + 1),
//
// where S_{l_i j} is the similarity (Eq. 2) between the i-th left phone of
// example j's context and the i-th left phone of the desired context, and S_{r_i j}
// the same on the right; C is the context width (1: the triphone). Context
// beyond either end of the utterance, or of the example's take, is sil.
//
// A phone the codebook has no example of cannot be ranked through the similarity
// matrix (an unobserved phone has no mean P^i, so Eq. 1 gives it no row): it is
// stood in for by the nearest observed phone of a fixed table of visually close
// phones (same place of articulation first), and the stand-in is logged. The same
// stand-in replaces an unobserved phone in a context, so that Eq. (3) can score it.

#include <cstdint>
#include <span>
#include <vector>

#include "platform/error.h"
#include "platform/htk_label.h"
#include "synth/codebook.h"
#include "synth/similarity_matrix.h"
#include "synth/speech/phone_set.h"

namespace th {

// Eq. (3): the similarity of a codebook example's context to the desired one.
// left[i] / right[i] are the (i+1)-th phones to the left / right; all four spans
// have the context width C as their size.
double contextScore(const SimilarityMatrix &similarity, std::span<const Phone> targetLeft,
                    std::span<const Phone> targetRight, std::span<const Phone> unitLeft,
                    std::span<const Phone> unitRight);

// The phones whose examples may stand for `phone` when it has none, nearest
// first (a fixed table by place of articulation and lip shape; empty for sil).
std::span<const Phone> visualNeighbours(Phone phone);

// One phone of the utterance to synthesise.
struct TargetPhone {
	Phone phone = Phone::Sil; // as asked
	double start = 0;         // seconds from the start of the utterance
	double end = 0;
	bool filler = false; // a sil put in a gap between labels (or before the first)
	double duration() const { return end - start; }
};

// Labels (HTK, ARPAbet + sil) to target phones: validates every name and time,
// and fills a gap between labels, or before the first one (the utterance starts
// at 0), with sil. Errors (InvalidArgument): no labels, a name outside the phone
// set, end <= start, labels out of order or overlapping, a negative start.
Result<std::vector<TargetPhone>> targetPhones(std::span<const Label> labels);

// An example chosen for one target phone.
struct UnitChoice {
	int32_t segment = 0; // index into Codebook::segments()
	double score = 0;    // s_j of Eq. (3)
	double weight = 0;   // its share of the blend (weights sum to 1)
};

class UnitSelector
{
public:
	// InvalidArgument for a codebook without segments or a context width < 0.
	static Result<UnitSelector> create(const Codebook &codebook, int context = 1);

	const Codebook &codebook() const { return codebook_; }
	int context() const { return context_; }

	// The observed phone whose examples synthesise `phone`: itself when the
	// codebook has examples of it, else its nearest observed visual neighbour,
	// else the observed phone of the same class with the most examples, else the
	// observed phone with the most examples.
	Phone standIn(Phone phone) const
	{
		return standIn_[static_cast<size_t>(phoneIndex(phone))];
	}

	// The `n` best examples (n >= 1; fewer when the codebook has fewer) of
	// `phones[k]` (through standIn()) for its context in `phones`, by Eq. (3),
	// best first; `targetDuration` (seconds) breaks ties in favour of examples of
	// similar duration, which need less warping, then the earlier segment wins.
	// Weights proportional to the scores, equal if every score is 0. Fills `out`
	// (its capacity is reused: no allocation once it holds n).
	void select(std::span<const TargetPhone> phones, size_t k, int n,
	            std::vector<UnitChoice> &out) const;

private:
	UnitSelector(const Codebook &codebook, int context);

	const Codebook &codebook_;
	int context_;
	std::array<Phone, kPhoneCount> standIn_{};
};

} // namespace th
