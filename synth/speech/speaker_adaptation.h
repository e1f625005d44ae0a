#pragma once

// The speaker's own ear: pocketsphinx's en-us acoustic model adapted by MAP
// (maximum a posteriori) re-estimation to the takes of one person's corpus,
// with the phones the corpus is labelled with (`align`'s labels) as the
// transcripts. It is the recogniser's half of a person-specific system, as the
// face model is the camera's: the speech drive recognises the speaker it was
// built for far better than a model trained on everyone.
//
// The adaptation itself is sphinxtrain's, the tool CMU documents for it
// (sphinx_fe for the features, bw for the Baum-Welch counts, map_adapt for
// the new parameters); Debian packages them as programs only, so they are run
// as programs. What is ours is what they need and Debian's model lacks: the
// transcripts and the phone dictionary from the labels, 16 kHz mono audio
// from the takes (resampled as the recogniser resamples), and the mixture
// weights, which Debian ships only quantised (sendump).

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "capture/corpus.h"
#include "capture/take_list.h"
#include "platform/error.h"
#include "platform/file.h"
#include "platform/htk_label.h"
#include "synth/speech/forced_aligner.h"

namespace th {

struct SpeakerAdaptationOptions {
	fs::path baseModel{ kPocketsphinxModelDir };
	fs::path sphinxtrainDir{ "/usr/lib/sphinxtrain" };            // package sphinxtrain
	fs::path sphinxFe{ "/usr/bin/sphinx_fe" };                    // sphinxbase-utils
	fs::path mdefConvert{ "/usr/bin/pocketsphinx_mdef_convert" }; // pocketsphinx
	std::string labelsName = "aligned.lab";
};

struct SpeakerAdaptation {
	size_t takes = 0;        // takes given
	size_t takesAligned = 0; // of them, the ones bw could align to their phones
	double audioSeconds = 0;
	double seconds = 0; // wall time
};

// One utterance to adapt to: its audio (a WAV) and the phones said in it.
struct AdaptationUtterance {
	std::string id;            // unique, a file name (no '/', space or brackets)
	fs::path audio;            // any rate and channel count; resampled to 16 kHz mono
	std::vector<Label> phones; // the project's phones, sil for pauses
	std::string source;        // where the phones came from, for messages
};

// Adapts options.baseModel to `utterances`, writing a pocketsphinx acoustic
// model folder at `outDir` (through a temporary sibling and a rename; an
// existing folder is replaced only when it is an adapted model, with its
// adaptation.json, which records `source`). Errors: NotFound for a missing
// tool, model or audio file (naming it), Corrupt for phones outside the
// project's set, Io when a tool fails (naming its log, which is kept),
// InvalidArgument for no utterances or when bw can align none of them.
Result<SpeakerAdaptation> adaptAcousticModel(std::span<const AdaptationUtterance> utterances,
                                             const fs::path &outDir, const std::string &source,
                                             const SpeakerAdaptationOptions &options,
                                             const TakeProgress &progress = {});

// The same for `takes` of `corpus`: their audio.wav and options.labelsName
// (NotFound, naming it, for a take without one).
Result<SpeakerAdaptation>
adaptAcousticModel(const Corpus &corpus, std::span<const std::string> takes, const fs::path &outDir,
                   const SpeakerAdaptationOptions &options, const TakeProgress &progress = {});

// Recordings that are not takes (`adapt-recogniser --list`: a voice without
// a camera), their phones from their transcripts by forced alignment, as
// `align` labels a take. A recording whose transcript cannot be aligned is
// left out and named in `skipped`; an unreadable one is an error.
Result<std::vector<AdaptationUtterance>> alignRecordings(std::span<const TakeListEntry> recordings,
                                                         const ForcedAlignerOptions &aligner,
                                                         std::vector<std::string> &skipped,
                                                         const TakeProgress &progress = {});

// pocketsphinx's quantised mixture weights (a "sendump" file: one byte a
// senone, codeword and feature stream, each -log base 1.0001 of the weight,
// shifted down 10 bits) as the float weights in sphinxtrain's layout
// (senone, stream, codeword), which bw and map_adapt read.
struct MixtureWeights {
	uint32_t senones = 0;
	uint32_t streams = 0;
	uint32_t codewords = 0;
	std::vector<float> weights; // senones x streams x codewords
};
// Corrupt, naming the file, for a header or size that does not add up (checked
// before anything is allocated); Unsupported for a clustered sendump.
Result<MixtureWeights> readSendump(const fs::path &path);
// sphinxtrain's binary mixture weight file ("s3" header, byte-order mark,
// dimensions, floats), written through a temporary file and a rename.
Status writeMixtureWeights(const fs::path &path, const MixtureWeights &mixw);

} // namespace th
