#include "alsa_test_card.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include <alsa/asoundlib.h>
#include <alsa/pcm_external.h>
#include <sys/eventfd.h>
#include <sys/timerfd.h>
#include <unistd.h>

namespace th::test {

namespace {

std::atomic<int64_t> clockNs{ 0 };
std::atomic<int64_t> waitStepNs{ 0 };
std::atomic<int> starts{ 0 };
int64_t startNs = 0;
bool running = false;
snd_pcm_ioplug_t card{};
snd_pcm_ioplug_callback_t callbacks{};

// Real-time mode (TH_TEST_CARD_REALTIME set when the card is opened), for a
// program that is not a test and cannot drive the clock: the card's clock is
// CLOCK_MONOTONIC, a timer wakes the reader every period, and the moment of
// each start is appended to the file TH_TEST_CARD_LOG ("start NS"), so that a
// test can tell when the file's first sample was captured.
bool realtime = false;
int timerFd = -1;

int64_t monotonicNow()
{
	timespec ts{};
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

int64_t cardNow()
{
	return realtime ? monotonicNow() : clockNs.load();
}

// Readable only while there is a wait step.
int pollFd()
{
	static const int fd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
	return fd;
}

// Frames captured since the start, as a sound card's DMA position.
int64_t capturedFrames(const snd_pcm_ioplug_t *io)
{
	if (!running)
		return 0;
	return (cardNow() - startNs) * static_cast<int64_t>(io->rate) / 1000000000;
}

int cardStart(snd_pcm_ioplug_t *io)
{
	startNs = cardNow();
	running = true;
	starts++;
	if (realtime) {
		const int64_t period = static_cast<int64_t>(io->period_size) * 1000000000 /
		                       static_cast<int64_t>(io->rate);
		itimerspec t{};
		t.it_interval.tv_sec = period / 1000000000;
		t.it_interval.tv_nsec = period % 1000000000;
		t.it_value = t.it_interval;
		timerfd_settime(timerFd, 0, &t, nullptr);
		if (const char *log = std::getenv("TH_TEST_CARD_LOG")) {
			if (std::FILE *f = std::fopen(log, "a")) {
				std::fprintf(f, "start %lld\n", static_cast<long long>(startNs));
				std::fclose(f);
			}
		}
	}
	return 0;
}

int cardStop(snd_pcm_ioplug_t *)
{
	running = false;
	return 0;
}

int cardPrepare(snd_pcm_ioplug_t *)
{
	running = false;
	return 0;
}

snd_pcm_sframes_t cardPointer(snd_pcm_ioplug_t *io)
{
	const int64_t captured = capturedFrames(io);
	if (captured - static_cast<int64_t>(io->appl_ptr) > static_cast<int64_t>(io->buffer_size))
		return -EPIPE;
	return static_cast<snd_pcm_sframes_t>(captured % static_cast<int64_t>(io->buffer_size));
}

snd_pcm_sframes_t cardTransfer(snd_pcm_ioplug_t *, const snd_pcm_channel_area_t *,
                               snd_pcm_uframes_t, snd_pcm_uframes_t size)
{
	// The file plugin above overwrites the samples with its file's.
	return static_cast<snd_pcm_sframes_t>(size);
}

int cardPollRevents(snd_pcm_ioplug_t *io, struct pollfd *, unsigned int, unsigned short *revents)
{
	if (realtime) {
		uint64_t ticks = 0;
		[[maybe_unused]] ssize_t n = read(timerFd, &ticks, sizeof(ticks));
	} else if (capturedFrames(io) <= static_cast<int64_t>(io->appl_ptr))
		clockNs += waitStepNs.load();
	*revents = capturedFrames(io) > static_cast<int64_t>(io->appl_ptr) ? POLLIN : 0;
	return 0;
}

} // namespace

void alsaTestCardReset()
{
	clockNs = 0;
	alsaTestCardSetWaitStep(0);
	starts = 0;
	running = false;
}

int64_t alsaTestCardNow()
{
	return clockNs.load();
}

void alsaTestCardAdvance(int64_t ns)
{
	clockNs += ns;
}

void alsaTestCardSetWaitStep(int64_t ns)
{
	waitStepNs = ns;
	// With a step, every poll wakes at once and lets the time pass; without,
	// the descriptor stays quiet and a poll blocks.
	uint64_t count = 1;
	[[maybe_unused]] ssize_t n = ns > 0 ? write(pollFd(), &count, sizeof(count))
	                                    : read(pollFd(), &count, sizeof(count));
}

int alsaTestCardStarts()
{
	return starts.load();
}

std::string alsaTestCardConfig(const std::string &name, const std::string &infile)
{
	return "pcm_type.th_test_card { lib \"" TH_ALSA_TEST_CARD "\" }\n"
	       "pcm." +
	       name + " { type file slave.pcm { type th_test_card } file \"/dev/null\" infile \"" +
	       infile + "\" format \"raw\" }\n";
}

} // namespace th::test

// alsa-lib finds the plugin by these two names in the library named above.
extern "C" {

__attribute__((visibility("default"))) int
_snd_pcm_th_test_card_open(snd_pcm_t **pcmp, const char *name, snd_config_t *, snd_config_t *,
                           snd_pcm_stream_t stream, int mode)
{
	using namespace th::test;
	if (stream != SND_PCM_STREAM_CAPTURE)
		return -EINVAL;
	callbacks = {};
	callbacks.start = cardStart;
	callbacks.stop = cardStop;
	callbacks.prepare = cardPrepare;
	callbacks.pointer = cardPointer;
	callbacks.transfer = cardTransfer;
	callbacks.poll_revents = cardPollRevents;
	card = {};
	card.version = SND_PCM_IOPLUG_VERSION;
	card.name = "th test card";
	card.callback = &callbacks;
	realtime = std::getenv("TH_TEST_CARD_REALTIME") != nullptr;
	if (realtime && timerFd < 0)
		timerFd = timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK);
	card.poll_fd = realtime ? timerFd : pollFd();
	card.poll_events = POLLIN;
	int err = snd_pcm_ioplug_create(&card, name, stream, mode);
	if (err < 0)
		return err;
	const unsigned int access[] = { SND_PCM_ACCESS_RW_INTERLEAVED };
	const unsigned int formats[] = { SND_PCM_FORMAT_S16_LE };
	snd_pcm_ioplug_set_param_list(&card, SND_PCM_IOPLUG_HW_ACCESS, 1, access);
	snd_pcm_ioplug_set_param_list(&card, SND_PCM_IOPLUG_HW_FORMAT, 1, formats);
	snd_pcm_ioplug_set_param_minmax(&card, SND_PCM_IOPLUG_HW_CHANNELS, 1, 2);
	snd_pcm_ioplug_set_param_minmax(&card, SND_PCM_IOPLUG_HW_RATE, 8000, 48000);
	snd_pcm_ioplug_set_param_minmax(&card, SND_PCM_IOPLUG_HW_PERIOD_BYTES, 32, 1 << 20);
	snd_pcm_ioplug_set_param_minmax(&card, SND_PCM_IOPLUG_HW_PERIODS, 2, 1024);
	*pcmp = card.pcm;
	return 0;
}

__attribute__((visibility("default"))) char __snd_pcm_th_test_card_open_dlsym_pcm_001;
}
