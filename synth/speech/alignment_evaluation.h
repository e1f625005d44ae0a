#pragma once

// The forced aligner against a corpus's ground-truth labels (`talkinghead eval
// align`): every take aligned afresh and its phone boundaries compared with the
// take's label file (the fixture corpus's espeak-ng times), overall, per phone
// class and per take, with the pauses each labelling puts inside sentences.

#include <map>
#include <span>
#include <string>
#include <vector>

#include "capture/corpus.h"
#include "platform/error.h"
#include "platform/htk_label.h"
#include "synth/speech/alignment_error.h"
#include "synth/speech/corpus_alignment.h"
#include "synth/speech/forced_aligner.h"

namespace th {

struct TakeAlignmentFigures {
	std::string id;
	BoundaryStats stats;
	bool samePhones = false; // the aligner found the truth's phone sequence
};

struct AlignmentEvaluation {
	size_t takes = 0;
	int aligned = 0;       // takes the aligner aligned
	int samePhones = 0;    // of them, with the truth's phone sequence
	int truthPhones = 0;   // non-silence phones of the truth, aligned takes only
	int matchedPhones = 0; // of them, paired with the aligner's
	int truthInnerPauses = 0, alignedInnerPauses = 0;
	BoundaryStats overall;
	std::map<std::string, BoundaryStats> byClass; // phoneClassName(), or "unknown"
	std::vector<TakeAlignmentFigures> perTake;    // the aligned takes, in corpus order
	std::vector<std::string> failures;            // why each other take failed
};

// Pauses between phones, not at the ends: sil labels with a phone either side.
int innerPauses(std::span<const Label> labels);

// Aligns every take of `corpus` (alignCorpus) and compares it with the take's
// `truthName` labels. A take the aligner fails on is listed in `failures`.
// Errors: a corpus without takes, a truth file that cannot be read (naming the
// take), an aligner that cannot be made.
Result<AlignmentEvaluation> evaluateAlignment(const Corpus &corpus, const std::string &truthName,
                                              const ForcedAlignerOptions &options, int threads,
                                              const TakeProgress &progress);

} // namespace th
