#pragma once

// Aligning the takes of a corpus to their transcripts: one take, or many on
// every core (what `align` and `eval align` run).

#include <functional>
#include <string>
#include <vector>

#include "capture/corpus.h"
#include "platform/error.h"
#include "platform/htk_label.h"
#include "synth/speech/forced_aligner.h"

namespace th {

// Aligns takes/<id>/audio.wav to takes/<id>/transcript.txt. Errors name the
// take and, for a file that cannot be read, the file.
Result<std::vector<Label>> alignTake(ForcedAligner &aligner, const Corpus &corpus,
                                     const std::string &id);

// Aligns every take in `ids` on up to `threads` threads (0: every core), one
// result per id in order. `progress(done, all, id)` is called (serialised)
// after each take.
std::vector<Result<std::vector<Label>>> alignTakes(ForcedAligner &aligner, const Corpus &corpus,
                                                   const std::vector<std::string> &ids, int threads,
                                                   const TakeProgress &progress);

// Aligns every take of `corpus` with a new aligner made from `options`. Fails
// only when the aligner cannot be made; each take has its own result.
Result<std::vector<Result<std::vector<Label>>>> alignCorpus(const ForcedAlignerOptions &options,
                                                            const Corpus &corpus, int threads,
                                                            const TakeProgress &progress);

} // namespace th
