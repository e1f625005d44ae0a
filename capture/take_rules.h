#pragma once

// What makes a take valid, in one place: the take writer refuses to commit a
// take that breaks these rules (its partial folder stays, with everything
// captured), and `corpus check` reports a committed take that breaks them.
// Each returns the fault without a file name; the caller names the file.

#include <cstdint>
#include <vector>

#include "platform/error.h"
#include "platform/htk_label.h"
#include "platform/landmarks_csv.h"

namespace th {

// landmarks.csv: one row a frame, frames 0 .. frames-1 in order, every
// coordinate finite and the table's sizes in agreement.
Status checkTakeLandmarks(const LandmarkTable &table, int64_t frames);

// phones.lab: at least one label, each starting where the one before ended,
// each name one word (what the HTK reader takes back), the last ending no
// later than `endHtk` (100 ns units: the end of the audio, or of the video
// for a corpus without sound). `media` names that end ("audio" or "video").
Status checkTakePhones(const std::vector<Label> &labels, int64_t endHtk, const char *media);

// audio.wav lasts as long as the video, to within one frame.
Status checkTakeAudioLength(int64_t audioFrames, int audioRate, int64_t frames, double fps);

} // namespace th
