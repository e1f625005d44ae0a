#pragma once

// The frame outputs of a command that makes video (`synth`, `render`): an MP4
// file with its sound track, a folder of numbered PNG frames, or both, opened as
// one FrameSinks so that each frame is composed once.

#include "platform/error.h"
#include "platform/file.h"
#include "render/frame_sink.h"
#include "render/video_writer.h"

namespace th {

// `video` (an MP4 with `format`) and `frames` (a PNG folder); an empty path is
// left out. Errors are the writers' (they name the file or folder).
Result<FrameSinks> openFrameOutputs(const fs::path &video, const fs::path &frames,
                                    const VideoFileFormat &format);

} // namespace th
