#include "capture/frame_source.h"

namespace th {

FrameSource::~FrameSource() = default;

} // namespace th
