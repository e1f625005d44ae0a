#include "synth/speech/pocketsphinx_decoder.h"

#include <cstdarg>
#include <cstdio>
#include <mutex>
#include <string>

#include <pocketsphinx.h>
#include <sphinxbase/err.h>

#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(Pocketsphinx)

namespace {

// sphinxbase formats each message and hands it to this callback, sometimes in
// pieces (INFOCONT continues a line). Collect per thread and log whole lines.
void pocketsphinxLog(void *, err_lvl_t, const char *format, ...)
{
	thread_local std::string pending;
	char buffer[1024];
	va_list args;
	va_start(args, format);
	std::vsnprintf(buffer, sizeof(buffer), format, args);
	va_end(args);
	pending += buffer;
	size_t newline;
	while ((newline = pending.find('\n')) != std::string::npos) {
		if (newline > 0)
			TH_LOG(Pocketsphinx, Debug) << pending.substr(0, newline);
		pending.erase(0, newline + 1);
	}
}

} // namespace

void routePocketsphinxLog()
{
	static std::once_flag once;
	std::call_once(once, [] {
		// The option dump of cmd_ln goes straight to the log FILE, not
		// through the callback.
		err_set_logfp(nullptr);
		err_set_callback(pocketsphinxLog, nullptr);
	});
}

Status checkAcousticModel(const fs::path &modelDir)
{
	for (const char *file : { "mdef", "means", "variances", "transition_matrices" }) {
		std::error_code ec;
		if (!fs::is_regular_file(modelDir / file, ec))
			return Error(ErrorCode::NotFound,
			             modelDir.string() +
			                     ": not a pocketsphinx acoustic model (no " + file +
			                     ")");
	}
	// The mixture weights, quantised (Debian's) or as floats (an adapted model).
	std::error_code ec;
	if (!fs::is_regular_file(modelDir / "sendump", ec) &&
	    !fs::is_regular_file(modelDir / "mixture_weights", ec))
		return Error(ErrorCode::NotFound, modelDir.string() +
		                                          ": not a pocketsphinx acoustic model (no "
		                                          "sendump or mixture_weights)");
	return {};
}

Result<ps_decoder_s *> makeDecoder(std::vector<std::string> args, const std::string &models)
{
	routePocketsphinxLog();
	std::vector<char *> argv;
	for (std::string &a : args)
		argv.push_back(a.data());
	cmd_ln_t *config = cmd_ln_parse_r(nullptr, ps_args(), static_cast<int32>(argv.size()),
	                                  argv.data(), TRUE);
	if (!config)
		return Error(ErrorCode::Internal, "pocketsphinx rejected the decoder options");
	ps_decoder_t *ps = ps_init(config);
	cmd_ln_free_r(config);
	if (!ps)
		return Error(ErrorCode::Corrupt,
		             models + ": pocketsphinx cannot load this acoustic model");
	return ps;
}

} // namespace th
