#pragma once

// What `align` and `eval align` share: aligning one take of a corpus, and
// aligning many on every core.

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "capture/corpus.h"
#include "platform/error.h"
#include "platform/htk_label.h"
#include "synth/speech/forced_aligner.h"

namespace th::cli {

// Aligns takes/<id>/audio.wav to takes/<id>/transcript.txt. Errors name the
// take and, for a file that cannot be read, the file.
Result<std::vector<Label>> alignTake(ForcedAligner &aligner, const Corpus &corpus,
                                     const std::string &id);

// Aligns every take in `ids` on up to `threads` threads (0: every core), one
// result per id in order. `progress(done, all, id)` is called (serialised)
// after each take.
std::vector<Result<std::vector<Label>>>
alignTakes(ForcedAligner &aligner, const Corpus &corpus, const std::vector<std::string> &ids,
           int threads, const std::function<void(int, int, const std::string &)> &progress);

// The aligner's tuning options, declared alike on `align` and `eval align`:
// --shift-ms, --pause-penalty, --espeak-alternatives.
void addAlignerOptions(CLI::App &cmd, ForcedAlignerOptions &options);

// Aligns every take of `corpus` with a new aligner made from `options`,
// printing "<command>: done/all takes (id)" on stderr unless `quiet`. Fails
// only when the aligner cannot be made; each take has its own result.
Result<std::vector<Result<std::vector<Label>>>> alignCorpus(const ForcedAlignerOptions &options,
                                                            const Corpus &corpus, int threads,
                                                            const std::string &command, bool quiet);

} // namespace th::cli
