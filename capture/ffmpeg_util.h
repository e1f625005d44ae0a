#pragma once

// Small pieces shared by the capture components that decode with FFmpeg's
// libraries; the header keeps FFmpeg's own headers out (formats are ints).

#include <string>

namespace th {

// FFmpeg's message for an AVERROR code.
std::string avErrorString(int err);

// libavcodec's full-range ("J") YUV pixel formats, which libswscale marks
// deprecated, as their plain twins; `fullRange` says whether it was one.
int plainPixelFormat(int format, bool &fullRange);

} // namespace th
