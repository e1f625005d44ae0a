// synth_bench: how much faster than real time visual speech synthesis runs, on
// the paper's test sentence (Section 5, Figure 1): "Charlie brought his dog out
// but their only pure intent was to catch churchgoers wearing turquoise."
//
// espeak-ng gives the phones and durations; then, timed apart, the synthesiser
// (unit selection by Eq. 3, warp, blend, concatenate, sample, smoothing spline:
// the face-space parameters), the landmarks, the shape-normalised images and
// the full frames (image warped onto the landmarks). Each figure is the median
// of --repeat runs, as a multiple of real time (sentence duration / time). One
// thread. Prints one JSON object to stdout (and to --json FILE).
//
// It needs a codebook and its face model: --codebook/--model, or the
// environment's TH_SYNTH_CODEBOOK/TH_SYNTH_MODEL. Exit 77 (skipped) when absent.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include "platform/file.h"
#include "synth/codebook.h"
#include "synth/speech/espeak_tts.h"
#include "synth/synthesised_face.h"
#include "synth/synthesiser.h"
#include "tracking/face_model.h"

namespace th {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr int kExitSkipped = 77;

constexpr const char *kSentence = "Charlie brought his dog out but their only pure intent was "
                                  "to catch churchgoers wearing turquoise.";

using Clock = std::chrono::steady_clock;

struct Args {
	std::string codebook, model, json, text = kSentence;
	int repeat = 200;
	int frameRepeat = 5;
	SynthesisOptions synthesis;
};

// Median seconds of `runs` calls of `body`.
double median(int runs, const std::function<void()> &body)
{
	std::vector<double> t;
	for (int i = 0; i < runs; ++i) {
		const auto t0 = Clock::now();
		body();
		t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
	}
	std::nth_element(t.begin(), t.begin() + static_cast<long>(t.size() / 2), t.end());
	return t[t.size() / 2];
}

int fail(const std::string &message, int code = kExitFailure)
{
	std::fprintf(stderr, "synth_bench: %s\n", message.c_str());
	return code;
}

int run(const Args &args)
{
	Result<Codebook> codebook = Codebook::load(args.codebook);
	if (!codebook)
		return fail(codebook.error().message());
	Result<FaceModel> model = FaceModel::load(args.model);
	if (!model)
		return fail(model.error().message());
	if (Status s = codebook->checkModel(*model, args.codebook); !s)
		return fail(s.error().message());
	Result<std::unique_ptr<EspeakTts>> tts = EspeakTts::create("en-us");
	if (!tts)
		return fail(tts.error().message());
	const auto tt0 = Clock::now();
	Result<Utterance> speech = (*tts)->speak(args.text);
	const double ttsSeconds = std::chrono::duration<double>(Clock::now() - tt0).count();
	if (!speech)
		return fail(speech.error().message());
	const double duration = static_cast<double>(speech->audio.size()) / speech->sampleRate;

	Result<Synthesiser> synth = Synthesiser::create(*codebook, args.synthesis);
	if (!synth)
		return fail(synth.error().message());
	Result<SynthesisedFace> renderer = SynthesisedFace::create(*model, *codebook);
	if (!renderer)
		return fail(renderer.error().message());
	const int64_t frames = framesFor(duration, synth->fps());

	Synthesis s;
	Status st = synth->synthesise(speech->phones, s, frames); // warm-up, and the output
	if (!st)
		return fail(st.error().message());
	const double params = median(args.repeat, [&] {
		Status r = synth->synthesise(speech->phones, s, frames);
		(void)r;
	});
	ShapeVector points;
	const double landmarks = median(args.repeat, [&] {
		for (size_t f = 0; f < s.frames(); ++f)
			renderer->landmarks(s, f, points);
	});
	cv::Mat image, frame;
	const cv::Mat background(288, 360, CV_8UC3, cv::Scalar(96, 96, 96));
	const double images = median(args.frameRepeat, [&] {
		for (size_t f = 0; f < s.frames(); ++f)
			renderer->shapeNormalisedImage(s, f, image);
	});
	const double full = median(args.frameRepeat, [&] {
		for (size_t f = 0; f < s.frames(); ++f)
			renderer->frame(s, f, background, frame);
	});

	auto entry = [&](double seconds) {
		return nlohmann::json{
			{ "seconds", seconds },
			{ "ms_per_frame", 1e3 * seconds / static_cast<double>(s.frames()) },
			{ "realtime_factor", seconds > 0 ? duration / seconds : 0.0 }
		};
	};
	nlohmann::json j;
	j["sentence"] = args.text;
	j["codebook"] = args.codebook;
	j["model"] = args.model;
	j["phones"] = s.phones.size();
	j["frames"] = s.frames();
	j["fps"] = s.fps;
	j["duration_seconds"] = duration;
	j["options"] = { { "units", args.synthesis.units },
		         { "context", args.synthesis.context },
		         { "smoothing_hz", args.synthesis.smoothingHz } };
	j["codebook_segments"] = codebook->segments().size();
	j["reference_pixels"] = model->warp().numPixels();
	j["tts"] = entry(ttsSeconds);
	j["parameters"] = entry(params);
	j["landmarks"] = entry(landmarks);
	j["shape_normalised_images"] = entry(images);
	j["frames_full"] = entry(full);
	j["threads"] = cv::getNumThreads();
	const std::string text = j.dump(2) + "\n";
	std::printf("%s", text.c_str());
	if (!args.json.empty())
		if (Status w = writeFileAtomic(args.json, text); !w)
			return fail(w.error().message());
	return kExitOk;
}

} // namespace
} // namespace th

int main(int argc, char **argv)
{
	th::Args args;
	CLI::App app{ "synth_bench: visual speech synthesis of the paper's test sentence, timed" };
	app.add_option("--codebook", args.codebook, "Codebook (default: $TH_SYNTH_CODEBOOK)");
	app.add_option("--model", args.model, "Its face model (default: $TH_SYNTH_MODEL)");
	app.add_option("--json", args.json, "Also write the JSON here");
	app.add_option("--text", args.text, "Another sentence")->capture_default_str();
	app.add_option("--repeat", args.repeat, "Runs of the parameter synthesis (median)")
	        ->capture_default_str()
	        ->check(CLI::Range(1, 100000));
	app.add_option("--frame-repeat", args.frameRepeat, "Runs of the image stages (median)")
	        ->capture_default_str()
	        ->check(CLI::Range(1, 1000));
	app.add_option("-n,--units", args.synthesis.units, "Examples blended per phone")
	        ->capture_default_str();
	app.add_option("--context", args.synthesis.context, "Context width C of Eq. (3)")
	        ->capture_default_str();
	try {
		app.parse(argc, argv);
	} catch (const CLI::ParseError &e) {
		return app.exit(e) == 0 ? th::kExitOk : th::kExitUsage;
	}
	auto fromEnv = [](std::string &value, const char *name) {
		if (value.empty())
			if (const char *env = std::getenv(name))
				value = env;
	};
	fromEnv(args.codebook, "TH_SYNTH_CODEBOOK");
	fromEnv(args.model, "TH_SYNTH_MODEL");
	std::error_code ec;
	if (args.codebook.empty() || args.model.empty() || !th::fs::exists(args.codebook, ec) ||
	    !th::fs::exists(args.model, ec)) {
		std::fprintf(stderr,
		             "synth_bench: skipped: no codebook or model (give --codebook and "
		             "--model, or set TH_SYNTH_CODEBOOK and TH_SYNTH_MODEL; make them with "
		             "`talkinghead train`, `track --corpus` and `codebook`)\n");
		return th::kExitSkipped;
	}
	// One thread, as the other benchmarks (OpenCV's own pool stays out of it).
	cv::setNumThreads(1);
	return th::run(args);
}
