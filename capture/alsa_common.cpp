#include "capture/alsa_common.h"

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <mutex>

#include <alsa/asoundlib.h>

namespace th {

TH_LOG_DEFINE_CATEGORY(alsa)

namespace alsa {

std::string errorText(int err)
{
	return snd_strerror(err);
}

bool isLoss(int err)
{
	return err == -ENODEV || err == -ESTRPIPE || err == -EBADFD || err == -ENXIO;
}

namespace {

// alsa-lib prints its own complaints to stderr; send them to our log instead,
// where the category's level decides (our errors carry the same facts). The
// format attribute says `fmt` is alsa-lib's printf format, as it is.
[[gnu::format(printf, 5, 6)]] void alsaLibMessage(const char *file, int line, const char *function,
                                                  int err, const char *fmt, ...)
{
	if (!thLogCategoryalsa().enabled(LogLevel::Debug))
		return;
	char text[512];
	va_list args;
	va_start(args, fmt);
	vsnprintf(text, sizeof(text), fmt, args);
	va_end(args);
	TH_LOG(alsa, Debug) << "alsa-lib " << file << ":" << line << " " << function << ": " << text
	                    << (err ? std::string(" (") + snd_strerror(err) + ")" : "");
}

} // namespace

void routeLibMessages()
{
	static std::once_flag once;
	std::call_once(once, [] { snd_lib_error_set_handler(alsaLibMessage); });
}

int openPcm(snd_pcm_t **pcm, const std::string &name, int stream, int mode, const std::string &text)
{
	if (text.empty())
		return snd_pcm_open(pcm, name.c_str(), static_cast<snd_pcm_stream_t>(stream), mode);
	snd_input_t *input = nullptr;
	int err = snd_input_buffer_open(&input, text.data(), static_cast<ssize_t>(text.size()));
	if (err < 0)
		return err;
	snd_config_t *top = nullptr;
	err = snd_config_top(&top);
	if (err >= 0)
		err = snd_config_load(top, input);
	snd_input_close(input);
	if (err >= 0)
		err = snd_pcm_open_lconf(pcm, name.c_str(), static_cast<snd_pcm_stream_t>(stream),
		                         mode, top);
	if (top)
		snd_config_delete(top);
	return err;
}

} // namespace alsa
} // namespace th
