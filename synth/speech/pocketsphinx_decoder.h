#pragma once

// What the forced aligner and the phone recogniser share of pocketsphinx:
// its log routed into the project's (category Pocketsphinx, at debug level),
// the acoustic model checked before pocketsphinx sees it, and a decoder made
// from command-line style options. pocketsphinx's own headers stay out of
// here: their integer typedefs clash with OpenCV's.

#include <string>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"

struct ps_decoder_s;

namespace th {

// sphinxbase's log is process-wide; -logfn would reopen a file per decoder
// and close the previous decoder's FILE under any thread still logging to
// it. Idempotent and thread-safe.
void routePocketsphinxLog();

// pocketsphinx aborts the process on some missing model files: NotFound,
// naming the folder and the file, before it can.
Status checkAcousticModel(const fs::path &modelDir);

// A decoder (ps_decoder_t) made from `args` ("-hmm", DIR, ...), or an error
// saying that pocketsphinx rejected the options or could not load `models`
// (named in the message). The caller frees it with ps_free().
Result<ps_decoder_s *> makeDecoder(std::vector<std::string> args, const std::string &models);

} // namespace th
