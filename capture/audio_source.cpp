#include "capture/audio_source.h"

namespace th {

AudioSource::~AudioSource() = default;

} // namespace th
