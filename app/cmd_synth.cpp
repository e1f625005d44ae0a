// talkinghead synth: text (or phones with durations) to a talking face
// (Section 5): espeak-ng for the phones, their durations and the sound; the
// codebook and the synthesiser for the face-space trajectory; the face model for
// landmarks, shape-normalised images and frames.

#include <chrono>
#include <cstdio>
#include <memory>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "app/cli.h"
#include "platform/htk_label.h"
#include "platform/landmarks_csv.h"
#include "platform/log.h"
#include "platform/wav.h"
#include "render/video_writer.h"
#include "synth/codebook.h"
#include "synth/speech/cmu_dict.h"
#include "synth/speech/espeak_tts.h"
#include "synth/synthesis_renderer.h"
#include "synth/synthesiser.h"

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
};

// A word of the text, as the dictionary spells words: lower case, without the
// punctuation around it.
std::vector<std::string> words(const std::string &text)
{
	std::vector<std::string> out;
	std::istringstream in(text);
	std::string w;
	while (in >> w) {
		auto keep = [](unsigned char c) {
			return std::isalnum(c) || c == '\'' || c >= 0x80;
		};
		size_t b = 0, e = w.size();
		while (b < e && !keep(static_cast<unsigned char>(w[b])))
			++b;
		while (e > b && !keep(static_cast<unsigned char>(w[e - 1])))
			--e;
		if (b == e)
			continue;
		std::string word = w.substr(b, e - b);
		for (char &c : word)
			c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
		out.push_back(word);
	}
	return out;
}

// espeak-ng pronounces any string, spelling out what it does not know letter by
// letter; a word that is neither in the CMU dictionary nor written in English
// letters (digits, hyphens and apostrophes allowed) is refused rather than read
// as a list of character names.
Status checkWords(const std::string &text)
{
	const std::vector<std::string> ws = words(text);
	if (ws.empty())
		return Error{ ErrorCode::InvalidArgument,
			      "--text has no words to speak (\"" + text + "\")" };
	Result<CmuDict> dict = CmuDict::read(std::string(kCmuDictPath));
	if (!dict) {
		TH_LOG(SynthCommand, Info) << "no CMU dictionary (" << dict.error().message()
		                           << "): words are not checked";
		return {};
	}
	for (const std::string &w : ws) {
		if (!dict->find(w).empty())
			continue;
		bool english = true;
		for (unsigned char c : w)
			english = english && (std::isalnum(c) || c == '\'' || c == '-');
		if (!english)
			return Error{
				ErrorCode::InvalidArgument,
				"unknown word \"" + w +
				        "\": not in the CMU dictionary, and not written in English "
				        "letters for espeak-ng to sound out"
			};
		TH_LOG(SynthCommand, Warning)
		        << "\"" << w << "\" is not in the CMU dictionary: espeak-ng's "
		        << "letter-to-sound rules pronounce it";
	}
	return {};
}

std::string paramsCsv(const Synthesis &s)
{
	std::string out = "frame,time";
	for (int k = 0; k < s.shapeParams; ++k)
		out += ",bs" + std::to_string(k);
	for (int k = 0; k < s.appearanceParams; ++k)
		out += ",ba" + std::to_string(k);
	out += "\n";
	char buf[64];
	for (size_t f = 0; f < s.frames(); ++f) {
		std::snprintf(buf, sizeof(buf), "%zu,%.6f", f, s.times[f]);
		out += buf;
		for (Eigen::Index d = 0; d < s.params.cols(); ++d) {
			std::snprintf(buf, sizeof(buf), ",%.6f",
			              s.params(static_cast<Eigen::Index>(f), d));
			out += buf;
		}
		out += "\n";
	}
	return out;
}

Status writePng(const fs::path &path, const cv::Mat &img)
{
	std::vector<uint8_t> png;
	if (!cv::imencode(".png", img, png))
		return Error{ ErrorCode::Io, path.string() + ": cannot encode the PNG" };
	return writeFileAtomic(
	        path, std::string_view(reinterpret_cast<const char *>(png.data()), png.size()));
}

int runSynth(const SynthArgs &args)
{
	if (args.textGiven == !args.phones.empty())
		return fail("synth needs --text or --phones (one of them)", kExitUsage);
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
		if (Status s = checkWords(args.text); !s)
			return fail(s.error());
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

	Result<SynthesisRenderer> renderer = SynthesisRenderer::create(*model, *codebook);
	if (!renderer)
		return fail(renderer.error().withContext(args.model));

	if (!args.paramsOut.empty())
		if (Status w = writeFileAtomic(args.paramsOut, paramsCsv(s)); !w)
			return fail(w.error());
	if (!args.landmarksOut.empty())
		if (Status w = writeLandmarksCsv(args.landmarksOut, renderer->landmarks(s)); !w)
			return fail(w.error());
	if (!args.phonesOut.empty())
		if (Status w = writeHtkLabels(args.phonesOut, phones); !w)
			return fail(w.error());
	if (!args.audioOut.empty()) {
		if (speech.sampleRate == 0)
			return fail("--audio-out needs --text (a label file brings no sound)",
			            kExitUsage);
		AudioClip clip{ speech.sampleRate, 1, speech.audio };
		if (Status w = writeWav(args.audioOut, clip); !w)
			return fail(w.error());
	}

	cv::Mat background;
	if (!args.background.empty()) {
		background = cv::imread(args.background, cv::IMREAD_COLOR);
		if (background.empty())
			return fail(args.background + ": cannot read the image");
	} else {
		background = cv::Mat(args.height, args.width, CV_8UC3, cv::Scalar(96, 96, 96));
	}
	if (!args.framesOut.empty()) {
		if (Status c = createDirectories(args.framesOut); !c)
			return fail(c.error());
		cv::Mat frame;
		for (size_t f = 0; f < s.frames(); ++f) {
			renderer->frame(s, f, background, frame);
			char name[32];
			std::snprintf(name, sizeof(name), "frame_%05zu.png", f);
			if (Status w = writePng(fs::path(args.framesOut) / name, frame); !w)
				return fail(w.error());
		}
	}
	if (!args.out.empty()) {
		// Section 5's output: the synthesised face, with the speech it says (a
		// label file brings no sound: the video then has no audio stream).
		VideoFileFormat format;
		format.width = background.cols;
		format.height = background.rows;
		format.fps = synth->fps();
		format.audioRate = speech.sampleRate;
		format.audioChannels = speech.sampleRate > 0 ? 1 : 0;
		Result<std::unique_ptr<Mp4Writer>> video = Mp4Writer::open(args.out, format);
		if (!video)
			return fail(video.error());
		cv::Mat frame;
		for (size_t f = 0; f < s.frames(); ++f) {
			renderer->frame(s, f, background, frame);
			if (Status w = (*video)->writeFrame(frame); !w)
				return fail(w.error());
		}
		if (speech.sampleRate > 0)
			if (Status w = (*video)->writeAudio(speech.audio); !w)
				return fail(w.error());
		if (Status w = (*video)->close(); !w)
			return fail(w.error());
	}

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
	CLI::App *cmd = app.add_subcommand(
	        "synth",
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
	        ->capture_default_str();
	cmd->add_option("--height", args->height, "Frame height without --background")
	        ->capture_default_str();
	cmd->add_option("--voice", args->voice, "espeak-ng voice")->capture_default_str();
	cmd->add_option("-n,--units", args->synthesis.units, "Examples blended per phone (n)")
	        ->capture_default_str()
	        ->check(CLI::Range(1, 100));
	cmd->add_option("--context", args->synthesis.context, "Context width C of Eq. (3)")
	        ->capture_default_str()
	        ->check(CLI::Range(0, 16));
	cmd->add_option("--smooth-hz", args->synthesis.smoothingHz,
	                "Cut-off of the smoothing spline, Hz (0: none)")
	        ->capture_default_str();
	cmd->add_option("--fps", args->synthesis.fps, "Output frame rate (0: the codebook's)")
	        ->capture_default_str()
	        ->check(CLI::NonNegativeNumber);
	cmd->add_flag("-q,--quiet", args->quiet, "No summary on stdout");
	cmd->callback([cmd, args, &exitCode] {
		args->textGiven = cmd->count("--text") > 0;
		exitCode = runSynth(*args);
	});
}

} // namespace th::cli
