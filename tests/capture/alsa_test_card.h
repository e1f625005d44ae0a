#pragma once

// A sound card for tests, inside alsa-lib: an I/O plugin (pcm_ioplug) whose
// hardware pointer follows a clock the test drives, and which overruns as a
// kernel driver does, when more than a buffer of frames waits unread. Use it
// as the slave of alsa-lib's file plugin: the samples come from the file, the
// timing and the faults from the card.

#include <cstdint>
#include <string>

namespace th::test {

// Back to time 0, stopped, no wait step.
void alsaTestCardReset();
// The card's clock (ns); moving it forward captures frames while running.
int64_t alsaTestCardNow();
void alsaTestCardAdvance(int64_t ns);
// Each time the reader polls with nothing to read, this much time passes
// (0: the poll blocks until interrupted).
void alsaTestCardSetWaitStep(int64_t ns);
// How often the stream was started.
int alsaTestCardStarts();

// alsa-lib configuration text defining PCM `name`: the file plugin reading
// `infile` (raw S16_LE) over this card, which offers S16_LE at 8-48 kHz with
// one or two channels.
std::string alsaTestCardConfig(const std::string &name, const std::string &infile);

} // namespace th::test
