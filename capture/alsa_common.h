#pragma once

// What the ALSA capture source and the ALSA playback share: alsa-lib's error
// text, which errors mean the device is gone, alsa-lib's own messages routed
// to our log, and opening a PCM from configuration text (a test's plugin
// graph) instead of the system's configuration.

#include <string>

#include "platform/log.h"

typedef struct _snd_pcm snd_pcm_t;

namespace th {

// The log category of every ALSA component.
TH_LOG_DECLARE_CATEGORY(alsa)

namespace alsa {

std::string errorText(int err);
// A device that went away (unplugged, or suspended under us) needs reopening;
// anything else alsa-lib reports is a fault of this stream.
bool isLoss(int err);
// Once per process: alsa-lib's complaints go to the "alsa" log category.
void routeLibMessages();
// Opens `name` for `stream` (SND_PCM_STREAM_CAPTURE or _PLAYBACK) with
// `mode`, from `configText` when it is not empty, else from the system's
// configuration. alsa-lib's negative error code, or 0.
int openPcm(snd_pcm_t **pcm, const std::string &name, int stream, int mode,
            const std::string &configText);

} // namespace alsa
} // namespace th
