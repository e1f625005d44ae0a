#include "app/cli.h"

#include <cstdio>

#include "platform/file.h"

namespace th::cli {

int fail(const Error &error)
{
	std::fprintf(stderr, "talkinghead: %s\n", error.message().c_str());
	return error.code() == ErrorCode::InvalidArgument ? kExitUsage : kExitFailure;
}

int fail(const std::string &message, int code)
{
	std::fprintf(stderr, "talkinghead: %s\n", message.c_str());
	return code;
}

int refuseOutputsThatAreInputs(const std::vector<std::string> &outputs,
                               const std::vector<std::string> &inputs)
{
	std::vector<fs::path> seen;
	for (const std::string &in : inputs)
		if (!in.empty())
			seen.emplace_back(in);
	for (const std::string &out : outputs) {
		if (out.empty())
			continue;
		if (Status s = checkOutputNotInput(out, seen); !s)
			return fail(s.error());
		// The outputs before this one count as inputs of it.
		seen.emplace_back(out);
	}
	return 0;
}

CLI::App *addCommand(CLI::App &parent, const std::string &name, const std::string &summary,
                     const std::string &details)
{
	CLI::App *cmd = parent.add_subcommand(name, summary);
	cmd->footer("\n" + details);
	return cmd;
}

void addSynthesisOptions(CLI::App &cmd, SynthesisOptions &options)
{
	cmd.add_option("-n,--units", options.units, "Examples blended per phone (n)")
	        ->capture_default_str()
	        ->check(CLI::Range(1, 100));
	cmd.add_option("--context", options.context, "Context width C of Eq. (3)")
	        ->capture_default_str()
	        ->check(CLI::Range(0, 16));
	cmd.add_option("--smooth-hz", options.smoothingHz,
	               "Cut-off of the smoothing spline, Hz (0: none)")
	        ->capture_default_str();
	cmd.add_option("--samples-per-frame", options.samplesPerFrame,
	               "Samples of the joined units per frame before the spline smooths them "
	               "(phones shorter than a frame still shape the movement)")
	        ->capture_default_str()
	        ->check(CLI::Range(1, 16));
	cmd.add_option("--closure-weight", options.closureWeight,
	               "Weight of the samples inside /p b m/ in the smoothing spline (the "
	               "others weigh 1)")
	        ->capture_default_str()
	        ->check(CLI::Range(0.001, 1000.0));
}

void addAlignerOptions(CLI::App &cmd, ForcedAlignerOptions &options)
{
	cmd.add_option("--shift-ms", options.boundaryShiftMs,
	               "Move every aligned boundary by this much (the bias correction)")
	        ->capture_default_str()
	        ->check(CLI::Range(-100.0, 100.0));
	cmd.add_option("--pause-penalty", options.pausePenaltyNats,
	               "What a pause between two words costs, in nats of acoustic "
	               "log-likelihood (0: pauses are free)")
	        ->capture_default_str()
	        ->check(CLI::Range(0.0, 100.0));
	cmd.add_flag("--espeak-alternatives", options.espeakAlternatives,
	             "Also offer espeak-ng's pronunciation of words the dictionary has");
}

void addAvatarOptions(CLI::App &cmd, AvatarVideoOptions &o)
{
	cmd.add_option("--avatar", o.avatar,
	               "The avatar: \"default\" (generated for the model, as `talkinghead "
	               "avatar` makes it) or a .glb/.gltf/.obj file with its correspondence")
	        ->capture_default_str();
	cmd.add_option("--avatar-width", o.render.width, "Avatar frame width")
	        ->capture_default_str()
	        ->check(CLI::Range(16, 4096));
	cmd.add_option("--avatar-height", o.render.height, "Avatar frame height")
	        ->capture_default_str()
	        ->check(CLI::Range(16, 4096));
	cmd.add_option("--framing", o.framing,
	               "bust (the whole avatar in the picture) or face (a close-up of the face)")
	        ->capture_default_str()
	        ->check(CLI::IsMember({ "bust", "face" }));
	cmd.add_option("--msaa", o.render.samples, "Multisampling: 1 (off) or 4 (about 2x slower)")
	        ->capture_default_str()
	        ->check(CLI::IsMember({ 1, 4 }));
	cmd.add_option("--yaw", o.yawDeg,
	               "Head yaw, degrees: the amplitude of a slow sweep (+/-), or a fixed "
	               "turn with --yaw-period 0")
	        ->capture_default_str()
	        ->check(CLI::Range(-89.0, 89.0));
	cmd.add_option("--yaw-period", o.yawPeriod, "Period of the yaw sweep, seconds (0: fixed)")
	        ->capture_default_str()
	        ->check(CLI::NonNegativeNumber);
	cmd.add_option("--rbf-sigma", o.rbf.sigma,
	               "phi(r) = exp(-r / sigma) of Eq. (5), mesh units (0: 64 reference pixels)")
	        ->capture_default_str()
	        ->check(CLI::NonNegativeNumber);
	cmd.add_option("--egl", o.eglPlatform,
	               "EGL platform: auto (a GPU device, then Mesa surfaceless), device, "
	               "surfaceless")
	        ->capture_default_str()
	        ->check(CLI::IsMember({ "auto", "device", "surfaceless" }));
}

TakeProgress takeProgress(const std::string &command, bool quiet)
{
	if (quiet)
		return {};
	return [command](int done, int all, const std::string &id) {
		std::fprintf(stderr, "\r%s: %d/%d takes (%s)   %s", command.c_str(), done, all,
		             id.c_str(), done == all ? "\n" : "");
	};
}

std::string audioUriFor(const std::string &audio, const std::string &video)
{
	if (audio != "auto")
		return audio;
	Result<SourceUri> uri = parseSourceUri(video);
	return uri && uri->scheme == "take" ? video : "none";
}

Result<std::unique_ptr<AudioSource>>
openAudioOption(const std::string &audio, const std::string &video, const SourceOptions &options)
{
	const std::string uri = audioUriFor(audio, video);
	if (uri == "none")
		return std::unique_ptr<AudioSource>{};
	return openAudioSource(uri, options);
}

} // namespace th::cli
