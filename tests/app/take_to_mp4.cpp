// take_to_mp4 CORPUS ID OUT.mp4 [--no-audio]: a take's frames and audio as an
// H.264 + AAC MP4, the kind of file a phone records, for the `corpus add` tests.

#include <cstdio>
#include <cstring>

#include "capture/corpus.h"
#include "capture/take_frame_source.h"
#include "platform/wav.h"
#include "render/video_writer.h"

namespace {

int fail(const std::string &message)
{
	std::fprintf(stderr, "take_to_mp4: %s\n", message.c_str());
	return 1;
}

} // namespace

int main(int argc, char **argv)
{
	using namespace th;
	if (argc < 4 || (argc == 5 && std::strcmp(argv[4], "--no-audio") != 0) || argc > 5)
		return fail("usage: take_to_mp4 CORPUS ID OUT.mp4 [--no-audio]");
	const bool audio = argc == 4;
	Result<Corpus> corpus = Corpus::open(argv[1]);
	if (!corpus)
		return fail(corpus.error().message());
	auto frames = TakeFrameSource::open(*corpus, argv[2]);
	if (!frames)
		return fail(frames.error().message());
	VideoFileFormat format;
	format.width = corpus->info().width;
	format.height = corpus->info().height;
	format.fps = corpus->info().fps;
	AudioClip clip;
	if (audio) {
		Result<AudioClip> wav = readWav(corpus->takeDir(argv[2]) / "audio.wav");
		if (!wav)
			return fail(wav.error().message());
		clip = std::move(*wav);
		format.audioRate = clip.sampleRate;
		format.audioChannels = clip.channels;
	}
	auto writer = Mp4Writer::open(argv[3], format);
	if (!writer)
		return fail(writer.error().message());
	Frame frame;
	while (true) {
		Result<bool> got = (*frames)->read(frame);
		if (!got)
			return fail(got.error().message());
		if (!*got)
			break;
		if (Status s = (*writer)->writeFrame(frame.image); !s)
			return fail(s.error().message());
	}
	if (audio)
		if (Status s = (*writer)->writeAudio(clip.samples); !s)
			return fail(s.error().message());
	if (Status s = (*writer)->close(); !s)
		return fail(s.error().message());
	return 0;
}
