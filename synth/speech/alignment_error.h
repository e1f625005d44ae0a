#pragma once

// How far one phone labelling's boundaries lie from another's: the aligner's
// accuracy against ground-truth labels (the fixture corpus's espeak-ng times).

#include <span>
#include <string>
#include <vector>

#include "platform/htk_label.h"

namespace th {

// One compared boundary: where the hypothesis puts it minus where the truth does.
struct BoundaryOffset {
	double seconds = 0;
	std::string phone; // the phone whose start (or end) it is
	bool end = false;
};

struct BoundaryComparison {
	// One per truth boundary whose phone the hypothesis has too: the start of
	// every non-silence phone, and the end of every one followed by silence or
	// by the end of the labels.
	std::vector<BoundaryOffset> offsets;
	int truthPhones = 0;      // non-silence phones in the truth
	int hypothesisPhones = 0; // non-silence phones in the hypothesis
	int matchedPhones = 0;    // paired by name in the edit-distance alignment
	// The edit distance: substitutions, insertions and deletions. Over
	// truthPhones it is the phone error rate.
	int edits = 0;
	bool samePhones = false; // the non-silence sequences are identical
};

// Pairs the two non-silence phone sequences by a minimum edit-distance
// alignment (substitutions, insertions and deletions cost 1) and compares the
// boundaries of phones paired with their own name. Silence ("sil") is never
// paired: where a pause goes is judged by the boundaries of the phones around it.
BoundaryComparison compareBoundaries(std::span<const Label> truth,
                                     std::span<const Label> hypothesis);

struct BoundaryStats {
	size_t count = 0;
	double biasMs = 0; // mean signed offset (hypothesis - truth)
	double meanMs = 0;
	double medianMs = 0;
	double within20 = 0; // share of errors <= 20 ms
	double within50 = 0; // share of errors <= 50 ms
	double maxMs = 0;
};

// Statistics of the absolute offsets (and the signed mean as the bias).
BoundaryStats boundaryStats(std::span<const BoundaryOffset> offsets);

} // namespace th
