#pragma once

// Any recording FFmpeg reads with a video and an audio stream (a phone's MP4,
// a clip of a published audio-visual corpus) made into a take of a corpus.
//
// The video is stored as MJPEG, what the take reader and every command after
// it read: MJPEG packets are copied as they are, any other codec is decoded
// and encoded as JPEG at high quality. Frame times are the container's
// presentation times (variable frame rates keep their true times), the first
// frame at 0 ns. The audio is decoded, resampled to the corpus's rate and
// channels, and laid on the frames' clock by the streams' start times: it
// covers the take from the first frame for frame_count / fps seconds (what a
// take's audio lasts), sound before the first frame dropped, silence where the
// recording has none.

#include <cstdint>
#include <string>

#include "capture/corpus.h"
#include "platform/error.h"
#include "platform/file.h"

namespace th {

struct TakeImportOptions {
	fs::path recording;
	std::string transcript;
	std::string id;       // empty: the next free id in the corpus's scheme (nextTakeId)
	int jpegQuality = 95; // when the video is re-encoded
};

struct TakeImportReport {
	std::string id;
	bool createdCorpus = false; // the corpus was made for this take
	std::string sourceCodec;    // the recording's video codec ("h264", "mjpeg", ...)
	bool copiedMjpeg = false;   // packets stored untouched, not re-encoded
	int64_t frames = 0;
	int64_t audioFrames = 0; // sample frames in audio.wav
	int sourceAudioRate = 0;
	// The recording's audio start minus its first frame's time: positive when the
	// sound starts late (silence put first), negative when it starts early (dropped).
	int64_t audioOffsetNs = 0;
};

// The next take id after the corpus's takes: the last take's prefix and
// zero-padded number counted on (s0012 after s0011), "s0001" in an empty
// corpus; never the id of a folder in takes/.
std::string nextTakeId(const Corpus &corpus);

// Imports `options.recording` into the corpus in `dir` as one take. A missing
// or empty `dir` becomes a new corpus with the recording's frame size, average
// frame rate (measured from the frame times where the container has none) and
// audio rate (mono); an existing corpus must have the
// recording's frame size and have audio. Refuses an id that exists, a file
// with no video or no audio stream, and a folder that is not a corpus. The
// take is written in takes/.<id>.partial and renamed into place, and the take
// list rewritten atomically; on any failure nothing is left behind (nor a
// corpus made for it). Errors name the recording or the corpus and the fault.
Result<TakeImportReport> importTake(const fs::path &dir, const TakeImportOptions &options);

} // namespace th
