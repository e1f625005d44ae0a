// talkinghead synth: text (or phones with durations) to a talking face
// (Section 5): espeak-ng for the phones, their durations and the sound; the
// codebook and the synthesiser for the face-space trajectory; the face model for
// landmarks, shape-normalised images and frames.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "app/cli.h"
#include "capture/image_file.h"
#include "live/synthesis_composer.h"
#include "platform/htk_label.h"
#include "platform/landmarks_csv.h"
#include "platform/log.h"
#include "platform/output_set.h"
#include "platform/wav.h"
#include "render/avatar_video.h"
#include "render/frame_outputs.h"
#include "synth/codebook.h"
#include "synth/speech/cmu_dict.h"
#include "synth/speech/espeak_tts.h"
#include "synth/speech/speakable_words.h"
#include "synth/synthesised_face.h"
#include "synth/synthesiser.h"
#include "tracking/contact_sheet.h"
#include "tracking/parameter_track.h"

namespace th::cli {

TH_LOG_DEFINE_CATEGORY(SynthCommand)

namespace {

struct SynthArgs {
	std::string codebook, model, text, phones, out, paramsOut, landmarksOut, framesOut,
	        audioOut, phonesOut, background, voice = "en-us";
	int width = 360, height = 288; // the corpus frame size of the paper
	SynthesisOptions synthesis;
	bool quiet = false;
	bool textGiven = false; // --text was on the command line (perhaps empty)
	// Section 5.1: the face on the avatar instead of, or beside, the 2D frame.
	AvatarVideoOptions avatar;
	bool avatarGiven = false;
	std::string layout = "auto"; // 2d, avatar, side-by-side
};

int runSynth(const SynthArgs &args)
{
	if (int rc = refuseOutputsThatAreInputs(
	            { args.out, args.paramsOut, args.landmarksOut, args.phonesOut, args.audioOut,
	              args.framesOut },
	            { args.codebook, args.model, args.phones,
	              args.avatar.avatar == "default" ? "" : args.avatar.avatar }))
		return rc;
	if (args.textGiven == !args.phones.empty())
		return fail("synth needs --text or --phones (one of them)", kExitUsage);
	if (!args.audioOut.empty() && !args.textGiven)
		return fail("--audio-out needs --text (a label file brings no sound)", kExitUsage);
	// Every output is written beside its target and renamed into place only
	// when all of them are written: a failure part-way replaces nothing.
	OutputSet outputs;
	fs::path paramsOut, landmarksOut, phonesOut, audioOut, framesOut, videoOut;
	for (auto [target, staged] :
	     { std::pair{ &args.paramsOut, &paramsOut },
	       std::pair{ &args.landmarksOut, &landmarksOut },
	       std::pair{ &args.phonesOut, &phonesOut }, std::pair{ &args.audioOut, &audioOut },
	       std::pair{ &args.out, &videoOut } }) {
		if (target->empty())
			continue;
		Result<fs::path> p = outputs.stageFile(*target);
		if (!p)
			return fail(p.error());
		*staged = *p;
	}
	if (!args.framesOut.empty()) {
		Result<fs::path> p = outputs.stageFolder(args.framesOut, isFrameFileName);
		if (!p)
			return fail(p.error());
		framesOut = *p;
	}
	if (args.textGiven && args.text.find_first_not_of(" \t\r\n") == std::string::npos)
		return fail("--text is empty: nothing to say", kExitUsage);
	Result<Codebook> codebook = Codebook::load(args.codebook);
	if (!codebook)
		return fail(codebook.error());
	Result<FaceModel> model = FaceModel::load(args.model);
	if (!model)
		return fail(model.error());
	if (Status s = codebook->checkModel(*model, args.codebook); !s)
		return fail(s.error());

	// Phones and durations: from espeak-ng with its speech, or from a label file.
	Utterance speech;
	std::vector<Label> phones;
	if (args.textGiven) {
		Result<CmuDict> dict = CmuDict::read(fs::path(kCmuDictPath));
		if (!dict)
			TH_LOG(SynthCommand, Info)
			        << "no CMU dictionary (" << dict.error().message()
			        << "): words are not checked";
		Result<SpeakableWords> words =
		        checkSpeakableWords(args.text, dict ? &*dict : nullptr);
		if (!words)
			return fail("--text: " + words.error().message());
		for (const std::string &w : words->soundedOut)
			TH_LOG(SynthCommand, Warning)
			        << "\"" << w << "\" is not in the CMU dictionary: espeak-ng's "
			        << "letter-to-sound rules pronounce it";
		Result<std::unique_ptr<EspeakTts>> tts = EspeakTts::create(args.voice);
		if (!tts)
			return fail(tts.error());
		Result<Utterance> u = (*tts)->speak(args.text);
		if (!u)
			return fail(u.error());
		speech = std::move(*u);
		phones = speech.phones;
	} else {
		Result<std::vector<Label>> l = readHtkLabels(args.phones);
		if (!l)
			return fail(l.error());
		if (l->empty())
			return fail(args.phones + ": no phones to synthesise");
		phones = std::move(*l);
	}

	Result<Synthesiser> synth = Synthesiser::create(*codebook, args.synthesis);
	if (!synth)
		return fail(synth.error());
	Synthesis s;
	// With speech, the video lasts as long as the audio.
	const int64_t frames =
	        speech.sampleRate > 0
	                ? framesFor(static_cast<double>(speech.audio.size()) / speech.sampleRate,
	                            synth->fps())
	                : 0;
	const auto t0 = std::chrono::steady_clock::now();
	Status st = synth->synthesise(phones, s, frames);
	const double seconds =
	        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	if (!st)
		return fail(st.error().withContext(args.textGiven ? "--text" : args.phones));

	Result<SynthesisedFace> renderer = SynthesisedFace::create(*model, *codebook);
	if (!renderer)
		return fail(renderer.error().withContext(args.model));

	if (!paramsOut.empty())
		if (Status w = writeFileAtomic(paramsOut,
		                               parameterCsv(s.times, s.params, s.shapeParams));
		    !w)
			return fail(outputs.explain(w.error()));
	if (!landmarksOut.empty())
		if (Status w = writeLandmarksCsv(landmarksOut, renderer->landmarks(s)); !w)
			return fail(outputs.explain(w.error()));
	if (!phonesOut.empty())
		if (Status w = writeHtkLabels(phonesOut, phones); !w)
			return fail(outputs.explain(w.error()));
	if (!audioOut.empty()) {
		AudioClip clip{ speech.sampleRate, 1, speech.audio };
		if (Status w = writeWav(audioOut, clip); !w)
			return fail(outputs.explain(w.error()));
	}

	cv::Mat background;
	if (!args.background.empty()) {
		Result<cv::Mat> image = readImageFile(args.background);
		if (!image)
			return fail(image.error());
		background = std::move(*image);
		// The video's frame size, bounded as --width and --height are.
		if (background.cols > 4096 || background.rows > 4096)
			return fail(args.background + ": the background is " +
			            std::to_string(background.cols) + "x" +
			            std::to_string(background.rows) +
			            " pixels; the frame may be at most 4096x4096");
	} else {
		background = cv::Mat(args.height, args.width, CV_8UC3, cv::Scalar(96, 96, 96));
	}
	std::string layout = args.layout;
	if (layout == "auto")
		layout = args.avatarGiven ? "avatar" : "2d";
	std::unique_ptr<AvatarVideo> avatar;
	if (layout != "2d") {
		Result<std::unique_ptr<AvatarVideo>> a = AvatarVideo::create(*model, args.avatar);
		if (!a)
			return fail(a.error());
		avatar = std::move(*a);
	}
	SynthesisComposer composer(*renderer, background, avatar.get(), layout == "side-by-side",
	                           synth->fps());
	// Section 5's output: the synthesised face, with the speech it says (a label
	// file brings no sound: the video then has no audio stream). Each frame is
	// composed once and written to every output asked for.
	VideoFileFormat format;
	format.width = composer.size().width;
	format.height = composer.size().height;
	format.fps = synth->fps();
	format.audioRate = speech.sampleRate;
	format.audioChannels = speech.sampleRate > 0 ? 1 : 0;
	Result<FrameSinks> opened = openFrameOutputs(videoOut, framesOut, format);
	if (!opened)
		return fail(outputs.explain(opened.error()));
	FrameSinks &sinks = *opened;
	if (!sinks.empty()) {
		cv::Mat frame;
		for (size_t f = 0; f < s.frames(); ++f) {
			if (Status r = composer.compose(s, f, frame); !r)
				return fail(r.error());
			if (Status w = sinks.writeFrame(frame); !w)
				return fail(outputs.explain(w.error()));
		}
		if (speech.sampleRate > 0)
			if (Status w = sinks.writeAudio(speech.audio); !w)
				return fail(outputs.explain(w.error()));
		if (Status w = sinks.close(); !w)
			return fail(outputs.explain(w.error()));
	}
	if (Status c = outputs.commit(); !c)
		return fail(c.error());

	if (!args.quiet) {
		int fallbacks = 0;
		for (const SynthesisedPhone &p : s.phones)
			fallbacks += p.source != p.target.phone;
		std::printf(
		        "%zu phones, %.2f s, %zu frames at %g fps; synthesised in %.2f ms (%.0fx "
		        "real time)%s\n",
		        s.phones.size(), s.duration(), s.frames(), s.fps, seconds * 1e3,
		        seconds > 0 ? s.duration() / seconds : 0.0,
		        fallbacks ? (", " + std::to_string(fallbacks) +
		                     " phone(s) without examples stood in for")
		                            .c_str()
		                  : "");
	}
	return kExitOk;
}

} // namespace

void addSynthCommand(CLI::App &app, int &exitCode)
{
	auto args = std::make_shared<SynthArgs>();
	CLI::App *cmd = addCommand(
	        app, "synth", "Synthesise a talking face from text or phone labels (Section 5)",
	        "Synthesise a talking face (Section 5) from --text (espeak-ng gives the phones,\n"
	        "their durations and the sound) or from --phones (an HTK label file, e.g. the\n"
	        "aligned phones of a real utterance). For each phone the n codebook examples in\n"
	        "the most similar contexts (Eq. 3, context width C) are time-warped to its\n"
	        "duration and blended by similarity; the concatenation is sampled at the frame\n"
	        "rate and smoothed by a smoothing spline, then applied to the face model.");
	cmd->add_option("--codebook", args->codebook, "Codebook (from `codebook`)")->required();
	cmd->add_option("--model", args->model, "The face model the codebook was made with")
	        ->required();
	cmd->add_option("--text", args->text, "What to say (English)");
	cmd->add_option("--phones", args->phones, "HTK label file of phones to synthesise");
	cmd->add_option("--out", args->out, "MP4 video with the speech (H.264 + AAC)");
	cmd->add_option("--params-out", args->paramsOut,
	                "CSV of the trajectory: frame,time,bs0..,ba0..");
	cmd->add_option("--landmarks-out", args->landmarksOut, "CSV of the landmarks per frame");
	cmd->add_option("--frames-out", args->framesOut, "Folder for every frame as PNG");
	cmd->add_option("--audio-out", args->audioOut, "WAV of the speech (with --text)");
	cmd->add_option("--phones-out", args->phonesOut, "HTK labels of the phones synthesised");
	cmd->add_option("--background", args->background,
	                "Image the face is drawn on (sets the frame size)");
	cmd->add_option("--width", args->width, "Frame width without --background")
	        ->capture_default_str()
	        ->check(CLI::Range(16, 4096));
	cmd->add_option("--height", args->height, "Frame height without --background")
	        ->capture_default_str()
	        ->check(CLI::Range(16, 4096));
	cmd->add_option("--voice", args->voice, "espeak-ng voice")->capture_default_str();
	addSynthesisOptions(*cmd, args->synthesis);
	cmd->add_option("--fps", args->synthesis.fps, "Output frame rate (0: the codebook's)")
	        ->capture_default_str()
	        ->check(CLI::Range(0.0, 240.0));
	addAvatarOptions(*cmd, args->avatar);
	cmd->add_option("--layout", args->layout,
	                "auto (avatar with --avatar, else 2d), 2d, avatar, or side-by-side (the 2D "
	                "frame scaled to the avatar's height, then the avatar)")
	        ->capture_default_str()
	        ->check(CLI::IsMember({ "auto", "2d", "avatar", "side-by-side" }));
	cmd->add_flag("-q,--quiet", args->quiet, "No summary on stdout");
	cmd->callback([cmd, args, &exitCode] {
		args->textGiven = cmd->count("--text") > 0;
		args->avatarGiven = cmd->count("--avatar") > 0;
		exitCode = runSynth(*args);
	});
}

} // namespace th::cli
