#pragma once

// Shared pieces of the command line: how library errors become messages and
// exit codes, and how commands register themselves.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "capture/corpus.h"
#include "capture/source_factory.h"
#include "platform/error.h"
#include "render/avatar_video.h"
#include "synth/speech/corpus_alignment.h"
#include "synth/speech/forced_aligner.h"
#include "synth/synthesiser.h"
#include "tracking/face_model.h"

namespace th::cli {

// Exit codes of every command.
enum ExitCode : int {
	kExitOk = 0,
	kExitFailure = 1, // the operation failed, or a check found faults
	kExitUsage = 2,   // the command line itself was wrong
};

// Refuses an output that is also an input, or that another output names too:
// writing it would destroy what the command reads, or one of its own results.
// Empty paths are options not given. Returns 0, or the exit code after the message.
int refuseOutputsThatAreInputs(const std::vector<std::string> &outputs,
                               const std::vector<std::string> &inputs);

// Print "talkinghead: <message>" to stderr and return the exit code for it.
int fail(const Error &error);
int fail(const std::string &message, int code = kExitFailure);

// -n/--units, --context and --smooth-hz of the synthesiser (synth, eval synth).
void addSynthesisOptions(CLI::App &cmd, SynthesisOptions &options);

// The aligner's tuning options, declared alike on `align` and `eval align`:
// --shift-ms, --pause-penalty, --espeak-alternatives.
void addAlignerOptions(CLI::App &cmd, ForcedAlignerOptions &options);

// --avatar, --avatar-width/height, --framing, --msaa, --yaw, --yaw-period,
// --rbf-sigma, --egl: shared by the commands that render the avatar.
void addAvatarOptions(CLI::App &cmd, AvatarVideoOptions &options);

// Prints "<command>: done/all takes (id)" on stderr as takes finish; nothing
// when `quiet`.
TakeProgress takeProgress(const std::string &command, bool quiet);

// The --audio option of live and record: a URI, "none", or "auto" (a take
// carries its own audio; a camera or a plain file has none that belongs to it
// for certain). audioUriFor gives the URI to open, or "none"; openAudioOption
// opens it (null for none).
std::string audioUriFor(const std::string &audio, const std::string &video);
Result<std::unique_ptr<AudioSource>>
openAudioOption(const std::string &audio, const std::string &video, const SourceOptions &options);

// Repairs every partial take of `corpus` (capture/take_repair.h), printing one
// line a take on stderr: what was kept, or why it could not be.
struct RepairOutcome {
	size_t found = 0, repaired = 0, failed = 0;
};
RepairOutcome repairCorpusTakes(Corpus &corpus);

// A command: `summary` is its one line in its parent's --help; `details`, the
// paragraph that explains it, is shown by its own --help.
CLI::App *addCommand(CLI::App &parent, const std::string &name, const std::string &summary,
                     const std::string &details);

// Each command file adds its subcommand(s) to the application; the callback
// stores the command's exit code in `exitCode`.
// The face-model options shared by train and eval.
void addModelOptions(CLI::App &cmd, FaceModelOptions &options);
// The fitting algorithm and map-project-out's prior weight, shared by track and
// eval track (app/cmd_track.cpp).
void addFitterOptions(CLI::App &cmd, std::string &algorithm, double &shapePrior);

void addFixtureCommand(CLI::App &app, int &exitCode);
// `devices` (app/cmd_devices.cpp): what can be captured from.
void addDevicesCommand(CLI::App &app, int &exitCode);
void addCorpusCommand(CLI::App &app, int &exitCode);
// `record` (app/cmd_record.cpp): a corpus from a camera and a microphone.
void addRecordCommand(CLI::App &app, int &exitCode);
void addLabelCommand(CLI::App &app, int &exitCode);
void addTrainCommand(CLI::App &app, int &exitCode);
void addTrackCommand(CLI::App &app, int &exitCode);
void addEvalCommand(CLI::App &app, int &exitCode);
// `codebook` and `similarity` (app/cmd_codebook.cpp).
void addCodebookCommand(CLI::App &app, int &exitCode);
void addAlignCommand(CLI::App &app, int &exitCode);
void addAdaptRecogniserCommand(CLI::App &app, int &exitCode);
// `eval align`: added to the eval command by addEvalCommand.
void addEvalAlignCommand(CLI::App &eval, int &exitCode);
void addEvalPhonesCommand(CLI::App &eval, int &exitCode);
void addEvalLiveSpeechCommand(CLI::App &eval, int &exitCode);
// `synth` (app/cmd_synth.cpp).
void addSynthCommand(CLI::App &app, int &exitCode);
// The avatar of Section 5.1 (app/cmd_avatar.cpp, app/cmd_render.cpp).
void addAvatarCommand(CLI::App &app, int &exitCode);
void addRenderCommand(CLI::App &app, int &exitCode);
void addLiveCommand(CLI::App &app, int &exitCode);
// `eval synth` (app/cmd_eval_synth.cpp): added to the eval command by addEvalCommand.
void addEvalSynthCommand(CLI::App &eval, int &exitCode);

} // namespace th::cli
