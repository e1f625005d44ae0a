// `talkinghead live` end to end through the real binary, on fixture takes
// replayed at their real 25 fps, with a model trained here from the fixture
// corpus: every sink at once (MP4 with the take's sound in sync, PNG frames,
// JSON lines, VMC bundles received by a liblo server and checked against the
// JSON's tracked face, the stats file); the live blendshapes against the
// fixture's ground truth; SIGINT leaving a playable MP4; a sink whose reader
// goes away reported while the others finish; `live --record` growing a
// codebook take by take, against the one built offline. Skips without EGL.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include "mp4_read_back.h"
#include "platform/correlation.h"
#include "platform/frames_csv.h"
#include "platform/landmarks_csv.h"
#include "platform/wav.h"
#include "render/egl_context.h"
#include "synth/codebook.h"
#include "temp_dir.h"
#include "vmc_receiver.h"

// Xlib last (it defines Status, None and Bool as macros): the preview test
// looks at the window.
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#undef Status
#undef None
#undef Bool

extern char **environ;

namespace th {
namespace {

const std::string kBinary = TH_TALKINGHEAD;
const fs::path kCorpus = fs::path(TH_SOURCE_DIR) / "fixtures" / "corpus";

// Runs a shell command line (bash, pipefail); its exit status.
int shell(const std::string &line)
{
	const std::string cmd = "bash -o pipefail -c '" + line + "'";
	const int rc = std::system(cmd.c_str());
	return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
}

std::string fileText(const fs::path &file)
{
	std::ifstream in(file);
	return std::string(std::istreambuf_iterator<char>(in), {});
}

std::vector<nlohmann::json> jsonLines(const fs::path &file)
{
	std::vector<nlohmann::json> out;
	std::ifstream in(file);
	std::string line;
	while (std::getline(in, line))
		out.push_back(nlohmann::json::parse(line)); // throws (fails the test) if not JSON
	return out;
}

// The lag (seconds) of `b` against `a` that correlates best, within +/- maxLag.
double bestLag(const std::vector<float> &a, const std::vector<float> &b, int rate, double maxLag)
{
	const int range = static_cast<int>(maxLag * rate);
	double best = -1e300;
	int bestK = 0;
	const int n = static_cast<int>(std::min(a.size(), b.size()));
	for (int k = -range; k <= range; ++k) {
		double sum = 0;
		for (int i = std::max(0, -k); i < n && i + k < n; ++i)
			sum += static_cast<double>(a[static_cast<size_t>(i)]) *
			       static_cast<double>(b[static_cast<size_t>(i + k)]);
		if (sum > best) {
			best = sum;
			bestK = k;
		}
	}
	return static_cast<double>(bestK) / rate;
}

double distance(const double *xy, int a, int b)
{
	return std::hypot(xy[2 * a] - xy[2 * b], xy[2 * a + 1] - xy[2 * b + 1]);
}

// live --record of one replayed fixture take, its id and transcript the
// prompt, every frame tracked; stderr in `log`.
int recordLive(const std::string &live, const fs::path &work, const fs::path &corpus,
               const std::string &id, const fs::path &into, const fs::path &codebook,
               const fs::path &log)
{
	const fs::path prompts = work / ("prompt-" + id);
	std::ofstream(prompts) << id << "\t" << fileText(corpus / "takes" / id / "transcript.txt")
	                       << "\n";
	return shell(live + " --video take:" + (corpus / id).string() + " --record " +
	             into.string() + " --prompts " + prompts.string() + " --extend " +
	             codebook.string() +
	             " --every-frame --avatar-width 160 --avatar-height 120 --out " +
	             (work / (id + ".mp4")).string() + " < /dev/null 2> " + log.string());
}

class LiveCli : public ::testing::Test
{
protected:
	static void SetUpTestSuite()
	{
		if (Result<std::unique_ptr<EglContext>> ctx = EglContext::create(); !ctx) {
			skip_ = ctx.error().message();
			return;
		}
		dir_ = new test::TempDir;
		corpus_ = dir_->path() / "c";
		model_ = dir_->path() / "model";
		ASSERT_EQ(shell("cp -a " + kCorpus.string() + " " + corpus_.string()), 0);
		ASSERT_EQ(shell(kBinary + " train --corpus " + corpus_.string() +
		                " --count 12 --out " + model_.string() + " > /dev/null"),
		          0);
	}
	static void TearDownTestSuite()
	{
		delete dir_;
		dir_ = nullptr;
	}
	void SetUp() override
	{
		if (!skip_.empty())
			GTEST_SKIP() << skip_;
	}

	static std::string take(const std::string &id) { return "take:" + (corpus_ / id).string(); }
	static std::string live() { return kBinary + " live --model " + model_.string(); }

	// The takes the speech and text drives speak, and the codebook of the
	// corpus without them, tracked and built as a user would (once).
	static inline const std::vector<std::string> kHeldOut = { "s0002", "s0009" };
	struct JawFollows {
		double own = 0, other = 0;
	};
	static JawFollows speechDriveJaw(const fs::path &codebook, const std::string &extra,
	                                 const std::string &said);
	// With Debian's model: measured once, by whichever test asks first.
	static JawFollows defaultSpeechJaw(const fs::path &codebook)
	{
		static std::optional<JawFollows> r;
		if (!r)
			r = speechDriveJaw(codebook, "", "speech: phone recogniser,");
		return *r;
	}
	static fs::path heldOutCodebook()
	{
		const fs::path cbCorpus = dir_->path() / "speech-corpus";
		const fs::path codebook = dir_->path() / "speech.thcb";
		if (fs::exists(codebook))
			return codebook;
		if (shell("cp -a " + corpus_.string() + " " + cbCorpus.string()) != 0)
			return {};
		nlohmann::json c = nlohmann::json::parse(fileText(cbCorpus / "corpus.json"));
		nlohmann::json kept = nlohmann::json::array();
		for (const auto &t : c["takes"])
			if (std::find(kHeldOut.begin(), kHeldOut.end(), t.get<std::string>()) ==
			    kHeldOut.end())
				kept.push_back(t);
		c["takes"] = kept;
		std::ofstream(cbCorpus / "corpus.json") << c.dump(2) << "\n";
		for (const std::string &id : kHeldOut)
			fs::remove_all(cbCorpus / "takes" / id);
		if (shell(kBinary + " track --corpus " + cbCorpus.string() + " --model " +
		          model_.string() + " -q > /dev/null 2>&1") != 0 ||
		    shell(kBinary + " codebook --corpus " + cbCorpus.string() + " --model " +
		          model_.string() + " --out " + codebook.string() + " > /dev/null") != 0)
			return {};
		return codebook;
	}
	// A fixture take's true mouth opening a frame (the inner lips' gaps over
	// the eye corners' distance), from its landmarks.
	static std::vector<double> mouthOpening(const std::string &id)
	{
		std::vector<double> gap;
		Result<LandmarkTable> truth =
		        readLandmarksCsv(corpus_ / "takes" / id / "landmarks.csv");
		EXPECT_TRUE(truth) << truth.error().message();
		if (!truth)
			return gap;
		for (size_t f = 0; f < truth->frame.size(); ++f) {
			const double *xy = truth->xy.data() + 2 * 68 * f;
			gap.push_back((distance(xy, 62, 66) + distance(xy, 61, 67) +
			               distance(xy, 63, 65)) /
			              (3 * distance(xy, 36, 45)));
		}
		return gap;
	}

	static inline std::string skip_;
	static inline test::TempDir *dir_ = nullptr;
	static inline fs::path corpus_, model_;
};

TEST_F(LiveCli, EverySinkAtOnceOnAReplayedTake)
{
	test::Receiver vmc;
	ASSERT_TRUE(vmc.ok());
	const fs::path out = dir_->path() / "all";
	fs::create_directories(out);
	const std::string id = "s0002"; // 63 frames
	const int rc = shell(live() + " --video " + take(id) + " --layout side-by-side" +
	                     " --avatar-width 160 --avatar-height 120" + " --out " +
	                     (out / "a.mp4").string() + " --frames " + (out / "f").string() +
	                     " --json " + (out / "lines.jsonl").string() +
	                     " --vmc 127.0.0.1:" + std::to_string(vmc.port()) + " --stats " +
	                     (out / "stats.json").string() + " 2> " + (out / "err").string());
	ASSERT_EQ(rc, 0) << shell("cat " + (out / "err").string());

	// The stats: every frame of the take came in.
	const std::vector<nlohmann::json> stats = jsonLines(out / "stats.json");
	ASSERT_FALSE(stats.empty());
	EXPECT_EQ(stats.back()["frames_in"].get<int>(), 63);
	const int delivered = stats.back()["frames_out"].get<int>();
	EXPECT_GT(delivered, 0);

	// JSON lines, in a file: one per frame delivered (no sink drops at 25 fps
	// here), each with the tracked face in full. The avatar's face eases in
	// from neutral over the run's first 0.25 s, and is the live one after
	// while the face is found.
	const std::vector<nlohmann::json> lines = jsonLines(out / "lines.jsonl");
	ASSERT_FALSE(lines.empty());
	EXPECT_LE(static_cast<int>(lines.size()), delivered);
	int live = 0;
	for (const nlohmann::json &j : lines)
		live += j["found"].get<bool>() && j["live_weight"].get<double>() == 1.0;
	EXPECT_GT(live, 0) << "the face never became the live one";
	for (const nlohmann::json &j : lines) {
		const double w = j["live_weight"].get<double>();
		EXPECT_GE(w, 0.0);
		EXPECT_LE(w, 1.0);
		if (j["seq"].get<int>() <= 2) {
			EXPECT_LT(w, 1.0) << "frame " << j["seq"];
		}
		EXPECT_EQ(j["landmarks"].size(), 136u);
		EXPECT_FALSE(j["b_s"].empty());
		EXPECT_FALSE(j["b_a"].empty());
		EXPECT_TRUE(j["blendshapes"].contains("jawOpen"));
		EXPECT_GE(j["t_sink_ns"].get<int64_t>(), j["t_capture_ns"].get<int64_t>());
	}

	// PNG frames of the side-by-side layout.
	int pngs = 0;
	for (const auto &e : fs::directory_iterator(out / "f"))
		pngs += e.path().extension() == ".png";
	EXPECT_GT(pngs, 0);
	EXPECT_LE(pngs, delivered);

	// VMC: a bundle per frame, its blendshapes the JSON's for the same frame
	// (matched by /VMC/Ext/T, the frame's time).
	ASSERT_TRUE(vmc.waitForBundles(static_cast<int>(lines.size()) / 2));
	std::map<long, std::map<std::string, double>> bundles;
	long t = -1;
	for (const test::Received &m : vmc.messages()) {
		if (m.path == "/VMC/Ext/T")
			t = std::lround(m.numbers.at(0) * 1000);
		else if (m.path == "/VMC/Ext/Blend/Val" && t >= 0)
			bundles[t][m.strings.at(0)] = m.numbers.at(0);
	}
	int matched = 0;
	for (const nlohmann::json &j : lines) {
		const long ms = j["seq"].get<long>() * 40; // 25 fps
		auto b = bundles.find(ms);
		if (b == bundles.end())
			continue;
		++matched;
		for (const auto &[name, value] : j["blendshapes"].items())
			EXPECT_NEAR(b->second.at(name), value.get<double>(), 1e-5) << name;
	}
	EXPECT_GE(matched, static_cast<int>(lines.size()) / 2);

	// The MP4 starts at the first frame the sinks got: on a busy machine the
	// live default (newest wins) may drop a frame at start-up, before the
	// time line is anchored. From there it runs to the take's end in frames
	// (later drops held), and its sound is in sync with the take's own within
	// a frame, counted from that first frame.
	const int first = lines.front()["seq"].get<int>();
	ASSERT_GE(first, 0);
	ASSERT_LT(first, 63);
	const test::ReadBack mp4 = test::readBack(out / "a.mp4");
	ASSERT_TRUE(mp4.opened);
	EXPECT_EQ(mp4.frames, 63 - first);
	Result<AudioClip> wav = readWav(corpus_ / "takes" / id / "audio.wav");
	ASSERT_TRUE(wav);
	ASSERT_EQ(mp4.sampleRate, wav->sampleRate);
	std::vector<float> source(wav->samples.size());
	for (size_t i = 0; i < source.size(); ++i)
		source[i] = static_cast<float>(wav->samples[i]) / 32768.0f;
	EXPECT_NEAR(static_cast<double>(mp4.audio.size()) / mp4.sampleRate, (63 - first) / 25.0,
	            0.1);
	const double lag =
	        bestLag(source, mp4.audio, mp4.sampleRate, 0.2 + first / 25.0) + first / 25.0;
	std::printf("MP4 sound against the take's, from frame %d: %.1f ms\n", first, lag * 1000);
	EXPECT_LT(std::abs(lag), 0.04);
}

TEST_F(LiveCli, BlendshapesFollowTheFixturesTrueFace)
{
	// Three takes tracked live, every frame (--every-frame: no drop, so the
	// figures do not depend on the machine's speed); the JSON's blendshapes
	// against the generator's landmarks (the fixture's ground truth,
	// landmarks.csv).
	std::vector<double> jaw, trueJaw, trueGap, blinkL, trueLid;
	for (const std::string id : { "s0002", "s0009", "s0012" }) {
		const fs::path lines = dir_->path() / (id + ".json");
		ASSERT_EQ(
		        shell(live() + " --video " + take(id) +
		              " --every-frame --avatar-width 64 --avatar-height 48 -q --json - > " +
		              lines.string()),
		        0);
		Result<LandmarkTable> truth =
		        readLandmarksCsv(corpus_ / "takes" / id / "landmarks.csv");
		ASSERT_TRUE(truth) << truth.error().message();
		for (const nlohmann::json &j : jsonLines(lines)) {
			const size_t f = j["seq"].get<size_t>();
			ASSERT_LT(f, truth->frame.size());
			const double *xy = truth->xy.data() + 2 * 68 * f;
			const double iod = distance(xy, 36, 45);
			jaw.push_back(j["blendshapes"]["jawOpen"].get<double>());
			trueJaw.push_back(distance(xy, 33, 8) / iod);
			trueGap.push_back((distance(xy, 62, 66) + distance(xy, 61, 67) +
			                   distance(xy, 63, 65)) /
			                  (3 * iod));
			blinkL.push_back(j["blendshapes"]["eyeBlinkLeft"].get<double>());
			trueLid.push_back((distance(xy, 43, 47) + distance(xy, 44, 46)) / iod);
		}
	}
	ASSERT_EQ(jaw.size(), 63u + 60u + 54u);
	// jawOpen measures the jaw's drop (chin below the nose): it must follow
	// the true one. Against the mouth opening (the inner lips apart) it can do
	// no better than the true jaw itself does, which on these frames is r =
	// 0.842 (the lips part and meet with the jaw half open): it must come
	// within 0.05 of that.
	const double r = pearsonCorrelation(jaw, trueGap);
	const double rj = pearsonCorrelation(jaw, trueJaw);
	const double rTrue = pearsonCorrelation(trueJaw, trueGap);
	std::printf("jawOpen against the true jaw drop: r = %.3f; against the true mouth opening: "
	            "r = %.3f (the true jaw drop's: %.3f), over %zu frames\n",
	            rj, r, rTrue, jaw.size());
	EXPECT_GE(rj, 0.9);
	EXPECT_GE(r, rTrue - 0.05);
	// A blink closes the lids; the blendshape rises as the true gap shrinks.
	const double rb = pearsonCorrelation(blinkL, trueLid);
	std::printf("eyeBlinkLeft against the true lid gap: r = %.3f\n", rb);
	EXPECT_LT(rb, -0.5);
}

// Maximal runs of frames where `on` holds: (first, last) pairs.
std::vector<std::pair<int, int>> runsOf(const std::vector<bool> &on)
{
	std::vector<std::pair<int, int>> out;
	int start = -1;
	for (int i = 0; i <= static_cast<int>(on.size()); ++i) {
		const bool here = i < static_cast<int>(on.size()) && on[static_cast<size_t>(i)];
		if (here && start < 0)
			start = i;
		if (!here && start >= 0) {
			out.emplace_back(start, i - 1);
			start = -1;
		}
	}
	return out;
}

TEST_F(LiveCli, EyeBlinkFindsTheBlinksOfTakesTheModelNeverSaw)
{
	// A new session of the fixture talker (another seed, blinking at a
	// conversation's rate, 26 a minute), tracked live by the model of the
	// bundled corpus. A true blink: the left eye's lid gap below half its median
	// over the take; a detected one: eyeBlinkLeft at 0.5 or more. They match when
	// they overlap, give or take a frame.
	const fs::path session = dir_->path() / "blinks";
	ASSERT_EQ(shell(kBinary + " fixture --out " + session.string() +
	                " --takes 12 --seed 11 --blink-rate 26 -q > /dev/null"),
	          0);
	int truths = 0, found = 0, detections = 0, right = 0;
	for (int k = 1; k <= 12; ++k) {
		char id[16];
		std::snprintf(id, sizeof(id), "s%04d", k);
		const fs::path lines = dir_->path() / (std::string("blink-") + id + ".json");
		ASSERT_EQ(
		        shell(kBinary + " live --model " + model_.string() +
		              " --video take:" + (session / id).string() +
		              " --every-frame --avatar-width 64 --avatar-height 48 -q --json - > " +
		              lines.string()),
		        0);
		Result<LandmarkTable> truth =
		        readLandmarksCsv(session / "takes" / id / "landmarks.csv");
		ASSERT_TRUE(truth) << truth.error().message();
		std::vector<double> gap;
		for (size_t f = 0; f < truth->rows(); ++f) {
			const double *xy = truth->row(f);
			gap.push_back((distance(xy, 43, 47) + distance(xy, 44, 46)) /
			              distance(xy, 36, 45));
		}
		std::vector<double> sorted = gap;
		std::sort(sorted.begin(), sorted.end());
		const double median = sorted[sorted.size() / 2];
		std::vector<bool> shut, blink(gap.size(), false);
		for (double g : gap)
			shut.push_back(g < 0.5 * median);
		for (const nlohmann::json &j : jsonLines(lines))
			blink.at(j["seq"].get<size_t>()) =
			        j["blendshapes"]["eyeBlinkLeft"].get<double>() >= 0.5;
		const auto trueRuns = runsOf(shut), seenRuns = runsOf(blink);
		auto meet = [](std::pair<int, int> a, std::pair<int, int> b) {
			return a.first <= b.second + 1 && b.first <= a.second + 1;
		};
		for (const auto &t : trueRuns)
			found += std::any_of(seenRuns.begin(), seenRuns.end(),
			                     [&](const auto &d) { return meet(t, d); });
		for (const auto &d : seenRuns)
			right += std::any_of(trueRuns.begin(), trueRuns.end(),
			                     [&](const auto &t) { return meet(t, d); });
		truths += static_cast<int>(trueRuns.size());
		detections += static_cast<int>(seenRuns.size());
	}
	std::printf("blinks: %d of %d found; %d of %d detections were blinks\n", found, truths,
	            right, detections);
	ASSERT_GE(truths, 5);               // enough blinks to say something
	EXPECT_GE(found, 0.9 * truths);     // recall
	EXPECT_GE(right, 0.9 * detections); // precision
}

TEST_F(LiveCli, SigintFinishesAPlayableMp4)
{
	const fs::path out = dir_->path() / "sigint";
	fs::create_directories(out);
	const std::string mp4 = (out / "a.mp4").string();
	const std::string json = (out / "l.json").string();
	std::vector<std::string> args = { kBinary,
		                          "live",
		                          "--model",
		                          model_.string(),
		                          "--video",
		                          take("s0002"),
		                          "--avatar-width",
		                          "64",
		                          "--avatar-height",
		                          "48",
		                          "-q",
		                          "--out",
		                          mp4,
		                          "--stats",
		                          (out / "stats.json").string() };
	std::vector<char *> argv;
	for (std::string &a : args)
		argv.push_back(a.data());
	argv.push_back(nullptr);
	pid_t pid = 0;
	ASSERT_EQ(posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);
	// Wait until frames flow (a stats record with frames out), then interrupt.
	auto flowing = [&] {
		const std::vector<std::string> lines = [&] {
			std::vector<std::string> l;
			std::ifstream in(out / "stats.json");
			for (std::string line; std::getline(in, line);)
				l.push_back(line);
			return l;
		}();
		return !lines.empty() &&
		       nlohmann::json::parse(lines.back())["frames_out"].get<int>() >= 5;
	};
	for (int i = 0; i < 600 && !flowing(); ++i)
		std::this_thread::sleep_for(std::chrono::milliseconds(50));
	kill(pid, SIGINT);
	int status = 0;
	ASSERT_EQ(waitpid(pid, &status, 0), pid);
	ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
	EXPECT_EQ(WEXITSTATUS(status), 0);
	const test::ReadBack m = test::readBack(mp4);
	ASSERT_TRUE(m.opened);
	EXPECT_GT(m.frames, 0);
	EXPECT_LT(m.frames, 63); // stopped early
	EXPECT_FALSE(m.audio.empty());
}

// The real V4L2 backend in the real binary, against the fake camera put at a
// device path by LD_PRELOAD (tests/app/fake_camera_preload.cpp), unplugged
// for 600 ms after 800 ms: the process reports it, reopens the camera and
// goes on tracking; frames flow on both sides of the hole.
TEST_F(LiveCli, ACameraUnpluggedMidStreamIsReopenedAndTrackingGoesOn)
{
	const fs::path out = dir_->path() / "unplug";
	fs::create_directories(out);
	ASSERT_EQ(shell(std::string(TH_TAKE_DIFF) + " --extract " +
	                (corpus_ / "takes" / "s0002").string() + " " + (out / "frames").string() +
	                " > /dev/null"),
	          0);
	const int rc =
	        shell("env LD_PRELOAD=" + std::string(TH_FAKE_CAMERA_PRELOAD) +
	              " TH_FAKE_CAMERA_FRAMES=" + (out / "frames").string() +
	              " TH_FAKE_CAMERA_VANISH=800:600 "
	              "ASAN_OPTIONS=${ASAN_OPTIONS:-}:verify_asan_link_order=0 " +
	              live() +
	              " --video \"v4l2:/dev/video-th0?width=360&height=288&fps=25\" --audio none "
	              "--duration 3 --avatar-width 64 --avatar-height 48 --json - > " +
	              (out / "l.json").string() + " 2> " + (out / "err").string());
	std::ifstream err(out / "err");
	const std::string text((std::istreambuf_iterator<char>(err)), {});
	ASSERT_EQ(rc, 0) << text;
	EXPECT_NE(text.find("device lost"), std::string::npos) << text;
	EXPECT_NE(text.find("reopening"), std::string::npos) << text;
	const std::vector<nlohmann::json> lines = jsonLines(out / "l.json");
	ASSERT_GT(lines.size(), 20u) << text;
	int64_t widest = 0;
	size_t after = 0;
	for (size_t i = 1; i < lines.size(); i++) {
		const int64_t gap = lines[i]["t_capture_ns"].get<int64_t>() -
		                    lines[i - 1]["t_capture_ns"].get<int64_t>();
		if (gap > widest) {
			widest = gap;
			after = lines.size() - i;
		}
	}
	EXPECT_GT(widest, 400'000'000) << "no hole where the camera was gone";
	EXPECT_GE(after, 10u) << "too few frames after the camera came back";
}

TEST_F(LiveCli, ASinkWhoseReaderGoesAwayIsReportedAndTheOthersFinish)
{
	const fs::path out = dir_->path() / "reader";
	fs::create_directories(out);
	// The JSON reader takes one line and leaves; the MP4 must still be whole.
	// Every frame (--every-frame), so that what the MP4 holds does not depend
	// on how fast this machine tracks (a busy one drops frames at start-up).
	const int rc = shell(live() + " --video " + take("s0002") +
	                     " --every-frame --avatar-width 64 --avatar-height 48 -q --out " +
	                     (out / "a.mp4").string() + " --json - 2> " + (out / "err").string() +
	                     " | head -n 1 > /dev/null");
	EXPECT_NE(rc, 0);
	EXPECT_LT(rc, 128);
	std::ifstream err(out / "err");
	const std::string text((std::istreambuf_iterator<char>(err)), {});
	EXPECT_NE(text.find("--json -"), std::string::npos) << text;
	const test::ReadBack m = test::readBack(out / "a.mp4");
	ASSERT_TRUE(m.opened);
	EXPECT_EQ(m.frames, 63);
}

TEST_F(LiveCli, RestartsFromTheLandmarkPredictorWhenAskedAndSaysWhatItNeeds)
{
	const std::string err = (dir_->path() / "predictor.err").string();
	// A model without the predictor's mapping, and a drive without boxes to
	// restart in: usage errors that say what is missing.
	EXPECT_EQ(shell(live() + " --video " + take("s0001") + " --predictor-restart 2> " + err),
	          2);
	EXPECT_EQ(shell("grep -q -- --predictor-mapping " + err), 0);
	EXPECT_EQ(shell(live() + " --video " + take("s0001") +
	                " --predictor-restart --no-detector 2> " + err),
	          2);
	EXPECT_EQ(shell("grep -q -- --no-detector " + err), 0);
	if (!fs::exists("/usr/share/dlib/shape_predictor_68_face_landmarks.dat"))
		GTEST_SKIP() << "dlib's landmark predictor is not installed (libdlib-data)";
	// With the mapping: every frame tracked, as without it. (Whether a
	// restart used the predictor depends on when its loading thread finishes;
	// FaceTracker's own tests check the restart.)
	const fs::path mapped = dir_->path() / "mapped.model";
	ASSERT_EQ(shell(kBinary + " train --corpus " + corpus_.string() +
	                " --count 12 --predictor-mapping --out " + mapped.string() +
	                " > /dev/null"),
	          0);
	const fs::path lines = dir_->path() / "predictor.json";
	ASSERT_EQ(shell(kBinary + " live --model " + mapped.string() + " --video " + take("s0002") +
	                " --predictor-restart --every-frame --avatar-width 64 --avatar-height 48 "
	                "-q --json - > " +
	                lines.string() + " 2> " + err),
	          0);
	EXPECT_EQ(jsonLines(lines).size(), 63u);
}

TEST_F(LiveCli, BadInputIsAClearErrorNamingIt)
{
	const std::string err = (dir_->path() / "bad.err").string();
	EXPECT_EQ(shell(live() + " --video take:/nonexistent/s0001 2> " + err), 1);
	EXPECT_EQ(shell("grep -q nonexistent " + err), 0);
	EXPECT_EQ(shell(kBinary + " live --model /nonexistent/model --video " + take("s0001") +
	                " 2> " + err),
	          1);
	EXPECT_EQ(shell("grep -q /nonexistent/model " + err), 0);
	EXPECT_EQ(shell(live() + " --video " + take("s0001") + " --vmc nowhere 2> " + err), 2);
	EXPECT_EQ(shell("grep -q nowhere " + err), 0);
	EXPECT_EQ(shell(live() + " --video " + take("s0001") + " --out " + model_.string() +
	                " 2> " + err),
	          2);
	// The speech drive: what it needs, said.
	EXPECT_EQ(shell(live() + " --drive speech --audio " + take("s0001") + " 2> " + err), 2);
	EXPECT_EQ(shell("grep -q -- --codebook " + err), 0);
	EXPECT_EQ(shell(live() + " --drive speech --codebook /nonexistent/cb 2> " + err), 2);
	EXPECT_EQ(shell("grep -q -- --audio " + err), 0);
	EXPECT_EQ(shell(live() + " --drive speech --codebook /nonexistent/cb --audio " +
	                take("s0001") + " 2> " + err),
	          1);
	EXPECT_EQ(shell("grep -q /nonexistent/cb " + err), 0);
	EXPECT_EQ(shell(live() + " --video " + take("s0001") + " --lag 100 2> " + err), 2);
	// The text drive: the same, and its own.
	EXPECT_EQ(shell(live() + " --drive text < /dev/null 2> " + err), 2);
	EXPECT_EQ(shell("grep -q -- --codebook " + err), 0);
	EXPECT_EQ(shell(live() + " --drive text --codebook /nonexistent/cb --audio " +
	                take("s0001") + " < /dev/null 2> " + err),
	          2);
	EXPECT_EQ(shell("grep -q -- \"takes no --audio\" " + err), 0);
	EXPECT_EQ(shell(live() + " --video " + take("s0001") + " --voice en-gb 2> " + err), 2);
	EXPECT_EQ(shell("grep -q -- \"--voice goes with\" " + err), 0);
	EXPECT_EQ(shell(live() + " --drive text --codebook /nonexistent/cb < /dev/null 2> " + err),
	          1);
	EXPECT_EQ(shell("grep -q /nonexistent/cb " + err), 0);
	EXPECT_EQ(shell(live() +
	                " --drive text --codebook /nonexistent/cb --text /nonexistent/lines "
	                "2> " +
	                err),
	          1);
	EXPECT_EQ(shell("grep -q /nonexistent/lines " + err), 0);
	EXPECT_EQ(shell(live() +
	                " --drive text --codebook /nonexistent/cb --voice xx-nonesuch "
	                "< /dev/null 2> " +
	                err),
	          1);
	EXPECT_EQ(shell("grep -q xx-nonesuch " + err), 0);
}

// The speech drive on each held-out take's sound, with `extra` options: every
// frame once, the MP4's sound in step; then the avatar's jaw over both takes
// against each take's own true mouth opening, and against the other take's
// (a mouth that moves, but not with this sound: both sentences open and
// close the mouth somewhere, and both start and end closed, so this is not
// zero).
LiveCli::JawFollows LiveCli::speechDriveJaw(const fs::path &codebook, const std::string &extra,
                                            const std::string &said)
{
	std::map<std::string, std::vector<double>> jaw, gap;
	for (const std::string &id : kHeldOut) {
		const std::string tag = id + (extra.empty() ? "" : "-x");
		const fs::path lines = dir_->path() / ("speech-" + tag + ".json");
		const fs::path mp4File = dir_->path() / ("speech-" + tag + ".mp4");
		const fs::path log = dir_->path() / ("speech-" + tag + ".log");
		EXPECT_EQ(shell(live() + " --drive speech --codebook " + codebook.string() + " " +
		                extra + " --audio " + take(id) +
		                " --every-frame --avatar-width 160 --avatar-height 120 --out " +
		                mp4File.string() + " --json - > " + lines.string() + " 2> " +
		                log.string()),
		          0)
		        << fileText(log);
		EXPECT_NE(fileText(log).find(said), std::string::npos) << fileText(log);

		Result<AudioClip> wav = readWav(corpus_ / "takes" / id / "audio.wav");
		EXPECT_TRUE(wav);
		if (!wav)
			return {};
		const double seconds = static_cast<double>(wav->frames()) / wav->sampleRate;
		const int frames = static_cast<int>(std::ceil(seconds * 25 - 1e-9));
		const std::vector<nlohmann::json> js = jsonLines(lines);
		// Every frame of the sound, once, in order.
		EXPECT_EQ(static_cast<int>(js.size()), frames);
		const std::vector<double> truth = mouthOpening(id);
		EXPECT_FALSE(truth.empty());
		for (size_t f = 0; f < js.size() && f < truth.size(); ++f) {
			EXPECT_EQ(js[f]["seq"].get<int>(), static_cast<int>(f));
			jaw[id].push_back(js[f]["blendshapes"]["jawOpen"].get<double>());
			gap[id].push_back(truth[f]);
		}

		// The MP4: a frame for every 40 ms of the sound, the sound in step.
		const test::ReadBack mp4 = test::readBack(mp4File);
		EXPECT_TRUE(mp4.opened);
		if (!mp4.opened || mp4.sampleRate <= 0)
			return {};
		EXPECT_EQ(mp4.frames, frames);
		std::vector<float> source(wav->samples.size());
		for (size_t i = 0; i < source.size(); ++i)
			source[i] = static_cast<float>(wav->samples[i]) / 32768.0f;
		const double lag = bestLag(source, mp4.audio, mp4.sampleRate, 0.3);
		std::printf("speech drive%s, take %s: %d frames, MP4 sound against the take's: "
		            "%.1f ms\n",
		            extra.empty() ? "" : " (adapted)", id.c_str(), frames, lag * 1000);
		EXPECT_LT(std::abs(lag), 0.04);
	}
	std::vector<double> jawAll, own, other;
	const size_t n = std::min(jaw["s0002"].size(), jaw["s0009"].size());
	for (const auto &[a, b] : { std::pair{ "s0002", "s0009" }, std::pair{ "s0009", "s0002" } })
		for (size_t f = 0; f < n; ++f) {
			jawAll.push_back(jaw[a][f]);
			own.push_back(gap[a][f]);
			other.push_back(gap[b][f]);
		}
	return { pearsonCorrelation(jawAll, own), pearsonCorrelation(jawAll, other) };
}

TEST_F(LiveCli, SpeechAloneDrivesTheAvatarsMouthInStepWithTheSound)
{
	const fs::path codebook = heldOutCodebook();
	ASSERT_FALSE(codebook.empty());
	const JawFollows r = defaultSpeechJaw(codebook);
	std::printf("speech-driven jawOpen against the true mouth opening: r = %.3f over both "
	            "takes; against the other take's: %.3f\n",
	            r.own, r.other);
	EXPECT_GT(r.own, 0.4);
	EXPECT_GT(r.own, r.other + 0.2);
}

TEST_F(LiveCli, TheRecogniserAdaptedToTheSpeakerMovesTheMouthCloserToTheSound)
{
	for (const char *tool : { "/usr/lib/sphinxtrain/bw", "/usr/lib/sphinxtrain/map_adapt",
	                          "/usr/bin/sphinx_fe", "/usr/bin/pocketsphinx_mdef_convert" })
		if (!fs::exists(tool))
			GTEST_SKIP() << tool << " absent (scripts/install-deps.sh installs it)";
	const fs::path codebook = heldOutCodebook();
	ASSERT_FALSE(codebook.empty());
	// Adapted to the codebook's ten takes, never to the two it speaks.
	const fs::path ear = dir_->path() / "speech-ear";
	ASSERT_EQ(shell(kBinary + " adapt-recogniser --corpus " +
	                (dir_->path() / "speech-corpus").string() + " --labels phones.lab --out " +
	                ear.string() + " -q > /dev/null"),
	          0);
	const JawFollows r =
	        speechDriveJaw(codebook, "--acoustic-model " + ear.string(),
	                       "speech: phone recogniser (acoustic model " + ear.string() + ")");
	const JawFollows base = defaultSpeechJaw(codebook);
	std::printf("speech-driven jawOpen, recogniser adapted: r = %.3f over both takes; "
	            "against the other take's: %.3f (Debian's model: %.3f and %.3f)\n",
	            r.own, r.other, base.own, base.other);
	// Measured: 0.611 and 0.048, against 0.521 and 0.210.
	EXPECT_GT(r.own, base.own + 0.05);
	EXPECT_GT(r.own - r.other, base.own - base.other + 0.15);
}

TEST_F(LiveCli, TextSpokenByTheVoiceDrivesTheAvatarsMouthInStepWithIt)
{
	// Each held-out take's transcript typed in: espeak-ng speaks it as the
	// fixture's talker did, so the take's face is the right answer, a lead
	// later. 400 ms: ten frames at 25 fps.
	const fs::path codebook = heldOutCodebook();
	ASSERT_FALSE(codebook.empty());
	const double lead = 0.4;
	const int shift = 10;
	std::map<std::string, std::vector<double>> jaw;
	for (const std::string &id : kHeldOut) {
		const nlohmann::json t =
		        nlohmann::json::parse(fileText(corpus_ / "takes" / id / "take.json"));
		const fs::path text = dir_->path() / ("text-" + id + ".txt");
		std::ofstream(text) << t["transcript"].get<std::string>() << "\n";
		const fs::path lines = dir_->path() / ("text-" + id + ".json");
		const fs::path mp4File = dir_->path() / ("text-" + id + ".mp4");
		const fs::path log = dir_->path() / ("text-" + id + ".log");
		// And played, through alsa-lib's file plugin: the sound a listener
		// hears, as raw samples.
		const fs::path played = dir_->path() / ("played-" + id + ".raw");
		const fs::path alsaConf = dir_->path() / ("play-" + id + ".conf");
		std::ofstream(alsaConf) << "pcm.th_play { type file slave.pcm { type null } file \""
		                        << played.string() << "\" format \"raw\" }\n";
		ASSERT_EQ(shell("ALSA_CONFIG_PATH=/usr/share/alsa/alsa.conf:" + alsaConf.string() +
		                " " + live() + " --drive text --codebook " + codebook.string() +
		                " --lag 400 --every-frame --avatar-width 160 --avatar-height 120 "
		                "--out " +
		                mp4File.string() + " --json - --play alsa:th_play < " +
		                text.string() + " > " + lines.string() + " 2> " + log.string()),
		          0)
		        << fileText(log);
		const std::string said = fileText(log);
		EXPECT_NE(said.find("text: espeak-ng en-us"), std::string::npos) << said;
		EXPECT_NE(said.find("1 line spoken"), std::string::npos) << said;

		// The MP4's sound is the take's, a lead later; a frame for every 40 ms.
		Result<AudioClip> wav = readWav(corpus_ / "takes" / id / "audio.wav");
		ASSERT_TRUE(wav);
		const test::ReadBack mp4 = test::readBack(mp4File);
		ASSERT_TRUE(mp4.opened);
		std::vector<float> source(wav->samples.size());
		for (size_t i = 0; i < source.size(); ++i)
			source[i] = static_cast<float>(wav->samples[i]) / 32768.0f;
		const double lag = bestLag(source, mp4.audio, mp4.sampleRate, 0.6);
		const std::vector<nlohmann::json> js = jsonLines(lines);
		std::printf("text drive, take %s: %zu frames, MP4 sound against the take's: %.1f "
		            "ms\n",
		            id.c_str(), js.size(), lag * 1000);
		EXPECT_NEAR(lag, lead, 0.01);
		// What was played is the take's sound exactly, a lead in.
		std::ifstream raw(played, std::ios::binary);
		std::vector<char> bytes((std::istreambuf_iterator<char>(raw)),
		                        std::istreambuf_iterator<char>());
		std::vector<int16_t> heard(bytes.size() / 2);
		std::memcpy(heard.data(), bytes.data(), heard.size() * 2);
		const size_t at = static_cast<size_t>(std::lround(lead * wav->sampleRate));
		ASSERT_GE(heard.size(), at + wav->samples.size());
		EXPECT_TRUE(std::equal(wav->samples.begin(), wav->samples.end(),
		                       heard.begin() + static_cast<std::ptrdiff_t>(at)));
		const double seconds = static_cast<double>(mp4.audio.size()) / mp4.sampleRate;
		EXPECT_NEAR(static_cast<double>(js.size()), seconds * 25, 1.5);
		EXPECT_EQ(mp4.frames, static_cast<int>(js.size()));
		for (size_t f = 0; f < js.size(); ++f) {
			ASSERT_EQ(js[f]["seq"].get<size_t>(), f);
			jaw[id].push_back(js[f]["blendshapes"]["jawOpen"].get<double>());
		}
	}
	// Each take's jaw, a lead later, against its own take's true mouth and
	// against the other's.
	std::vector<double> jawAll, own, other;
	const std::vector<double> a = mouthOpening(kHeldOut[0]), b = mouthOpening(kHeldOut[1]);
	const size_t n = std::min(a.size(), b.size());
	for (const auto &[id, mine, theirs] :
	     { std::tuple{ kHeldOut[0], &a, &b }, std::tuple{ kHeldOut[1], &b, &a } })
		for (size_t f = 0; f < n && f + shift < jaw[id].size(); ++f) {
			jawAll.push_back(jaw[id][f + shift]);
			own.push_back((*mine)[f]);
			other.push_back((*theirs)[f]);
		}
	const double rOwn = pearsonCorrelation(jawAll, own);
	const double rOther = pearsonCorrelation(jawAll, other);
	std::printf("text-driven jawOpen against the true mouth opening: r = %.3f over both "
	            "takes; against the other take's: %.3f\n",
	            rOwn, rOther);
	EXPECT_GT(rOwn, 0.6);
	EXPECT_GT(rOwn, rOther + 0.3);
}

TEST_F(LiveCli, TextFromAnAssistantsSocketIsSpokenUntilItHangsUp)
{
	// The assistant listens on a Unix socket; the avatar connects to it, as
	// --json does, speaks each line it sends, and ends when it hangs up.
	const fs::path codebook = heldOutCodebook();
	ASSERT_FALSE(codebook.empty());
	const fs::path sock = dir_->path() / "assistant.sock";
	const int listener = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
	ASSERT_GE(listener, 0);
	sockaddr_un a{};
	a.sun_family = AF_UNIX;
	ASSERT_LT(sock.string().size(), sizeof(a.sun_path));
	std::memcpy(a.sun_path, sock.c_str(), sock.string().size() + 1);
	ASSERT_EQ(::bind(listener, reinterpret_cast<const sockaddr *>(&a), sizeof(a)), 0);
	ASSERT_EQ(::listen(listener, 1), 0);
	std::thread assistant([listener] {
		const int peer = ::accept(listener, nullptr, nullptr);
		if (peer < 0)
			return;
		const std::string lines = "Hello there.\nHow are you today?\n";
		EXPECT_EQ(::write(peer, lines.data(), lines.size()),
		          static_cast<ssize_t>(lines.size()));
		::close(peer);
	});
	const fs::path out = dir_->path() / "socket-text.json";
	const fs::path log = dir_->path() / "socket-text.log";
	const int rc = shell(live() + " --drive text --codebook " + codebook.string() + " --text " +
	                     sock.string() +
	                     " --every-frame --avatar-width 160 --avatar-height 120 --json - > " +
	                     out.string() + " 2> " + log.string());
	assistant.join();
	::close(listener);
	ASSERT_EQ(rc, 0) << fileText(log);
	const std::string said = fileText(log);
	EXPECT_NE(said.find("2 lines spoken"), std::string::npos) << said;
	// Two lines of speech: well over a second of frames, the mouth open in some.
	const std::vector<nlohmann::json> js = jsonLines(out);
	EXPECT_GT(js.size(), 40u);
	double widest = 0;
	for (const nlohmann::json &j : js)
		widest = std::max(widest, j["blendshapes"]["jawOpen"].get<double>());
	EXPECT_GT(widest, 0.2);

	// Nothing listening: refused at once, naming the socket.
	const fs::path err = dir_->path() / "socket-text.err";
	EXPECT_EQ(shell(live() + " --drive text --codebook " + codebook.string() + " --text " +
	                sock.string() + " < /dev/null 2> " + err.string()),
	          1);
	EXPECT_NE(fileText(err).find("nothing listening"), std::string::npos) << fileText(err);
}

TEST_F(LiveCli, ACodebookGrownLiveFromReplayedTakesMatchesTheOneBuiltOffline)
{
	const fs::path corpus = dir_->path() / "grown";
	const fs::path codebook = dir_->path() / "live.thcb";
	const std::vector<std::string> ids = { "s0002", "s0009", "s0012" };
	for (size_t i = 0; i < ids.size(); ++i) {
		const fs::path log = dir_->path() / (ids[i] + ".log");
		ASSERT_EQ(recordLive(live(), dir_->path(), corpus_, ids[i], corpus, codebook, log),
		          0)
		        << fileText(log);
		// The take is the replayed one, whole: every frame and sample.
		Result<std::vector<int64_t>> got =
		        readFramesCsv(corpus / "takes" / ids[i] / "frames.csv");
		Result<std::vector<int64_t>> want =
		        readFramesCsv(corpus_ / "takes" / ids[i] / "frames.csv");
		ASSERT_TRUE(got && want);
		EXPECT_EQ(*got, *want) << ids[i];
		Result<AudioClip> gotWav = readWav(corpus / "takes" / ids[i] / "audio.wav");
		Result<AudioClip> wantWav = readWav(corpus_ / "takes" / ids[i] / "audio.wav");
		ASSERT_TRUE(gotWav && wantWav);
		EXPECT_EQ(gotWav->samples, wantWav->samples) << ids[i];
		// The codebook grew by this take.
		Result<Codebook> cb = Codebook::load(codebook);
		ASSERT_TRUE(cb) << cb.error().message();
		ASSERT_EQ(cb->takes().size(), i + 1) << fileText(log);
		EXPECT_EQ(cb->takes().back().id, ids[i]);
		EXPECT_NE(fileText(log).find("take " + ids[i] + ": " + std::to_string(got->size()) +
		                             " frames tracked live"),
		          std::string::npos)
		        << fileText(log);
	}

	// Offline, from the same takes: tracked again, aligned again, built at once.
	const fs::path offlineCorpus = dir_->path() / "offline";
	const fs::path offline = dir_->path() / "offline.thcb";
	ASSERT_EQ(shell("cp -a " + corpus.string() + " " + offlineCorpus.string()), 0);
	ASSERT_EQ(shell(kBinary + " track --model " + model_.string() + " --corpus " +
	                offlineCorpus.string() + " > /dev/null 2>&1"),
	          0);
	ASSERT_EQ(shell(kBinary + " align --force --corpus " + offlineCorpus.string() +
	                " > /dev/null 2>&1"),
	          0);
	ASSERT_EQ(shell(kBinary + " codebook --corpus " + offlineCorpus.string() + " --model " +
	                model_.string() + " --out " + offline.string() + " > /dev/null"),
	          0);
	Result<Codebook> a = Codebook::load(codebook);
	Result<Codebook> b = Codebook::load(offline);
	ASSERT_TRUE(a && b);

	// The same takes and phone segments, to the sample: the same aligner on the
	// same audio.
	ASSERT_EQ(a->takes().size(), b->takes().size());
	for (size_t t = 0; t < a->takes().size(); ++t) {
		EXPECT_EQ(a->takes()[t].id, b->takes()[t].id);
		EXPECT_EQ(a->takes()[t].frames, b->takes()[t].frames);
	}
	ASSERT_EQ(a->segments().size(), b->segments().size());
	for (size_t s = 0; s < a->segments().size(); ++s) {
		EXPECT_EQ(a->segments()[s].phone, b->segments()[s].phone);
		EXPECT_DOUBLE_EQ(a->segments()[s].start, b->segments()[s].start);
		EXPECT_DOUBLE_EQ(a->segments()[s].end, b->segments()[s].end);
	}

	// The trajectories: the live tracker and `track` fit the same frames with
	// the same model; they differ where the live one is re-initialised from
	// the detector on its side thread, a frame or two later than `track`
	// (which waits for it). Measured in the model's standard deviations, over
	// every observation's samples (what the similarity matrix is made of).
	const Eigen::MatrixXd &sa = a->observationSamples();
	const Eigen::MatrixXd &sb = b->observationSamples();
	ASSERT_EQ(sa.rows(), sb.rows());
	ASSERT_EQ(sa.cols(), sb.cols());
	const int dims = a->dims();
	const int per = static_cast<int>(sa.cols()) / dims;
	double worst = 0, sumSq = 0;
	for (Eigen::Index r = 0; r < sa.rows(); ++r)
		for (int d = 0; d < dims; ++d) {
			const double sd = std::sqrt(a->modelVariances()[d]);
			for (int k = 0; k < per; ++k) {
				const double e =
				        std::abs(sa(r, d * per + k) - sb(r, d * per + k)) / sd;
				worst = std::max(worst, e);
				sumSq += e * e;
			}
		}
	const double rms = std::sqrt(sumSq / static_cast<double>(sa.size()));
	const double simDiff = (a->similarity().similarities() - b->similarity().similarities())
	                               .cwiseAbs()
	                               .maxCoeff();
	std::printf("live-grown vs offline codebook, %zu takes, %zu segments: samples differ by "
	            "%.4f sd rms, %.4f sd at most; similarity S by %.4f at most\n",
	            a->takes().size(), a->segments().size(), rms, worst, simDiff);
	// Measured: 0.0003 rms, 0.010 at most, S 0.0001 (docs/live.md).
	EXPECT_LT(rms, 0.01);
	EXPECT_LT(worst, 0.2);
	EXPECT_LT(simDiff, 0.01);
}

// A process running `args`, with `env` ("NAME=VALUE", replacing NAME) added
// to this one's environment.
pid_t spawnWith(std::vector<std::string> args, const std::vector<std::string> &env)
{
	std::vector<std::string> vars;
	for (char **e = environ; *e; ++e) {
		const std::string v = *e;
		bool replaced = false;
		for (const std::string &n : env)
			replaced |= v.compare(0, n.find('=') + 1, n, 0, n.find('=') + 1) == 0;
		if (!replaced)
			vars.push_back(v);
	}
	vars.insert(vars.end(), env.begin(), env.end());
	std::vector<char *> argv, envp;
	for (std::string &a : args)
		argv.push_back(a.data());
	argv.push_back(nullptr);
	for (std::string &v : vars)
		envp.push_back(v.data());
	envp.push_back(nullptr);
	pid_t pid = 0;
	if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), envp.data()) != 0)
		return -1;
	return pid;
}

int exitStatus(pid_t pid)
{
	int status = 0;
	if (waitpid(pid, &status, 0) != pid)
		return -1;
	return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// An X server of its own for a test (Xvfb), gone with it.
class VirtualDisplay
{
public:
	VirtualDisplay()
	{
		if (shell("command -v Xvfb > /dev/null") != 0)
			return;
		for (int n = 60 + static_cast<int>(getpid() % 100); n < 400; ++n) {
			const fs::path socket = "/tmp/.X11-unix/X" + std::to_string(n);
			if (fs::exists(socket) ||
			    fs::exists("/tmp/.X" + std::to_string(n) + "-lock"))
				continue;
			pid_ = spawnWith({ "Xvfb", ":" + std::to_string(n), "-screen", "0",
			                   "1024x768x24", "-nolisten", "tcp" },
			                 {});
			for (int i = 0; i < 100 && !fs::exists(socket); ++i)
				std::this_thread::sleep_for(std::chrono::milliseconds(50));
			if (fs::exists(socket))
				name_ = ":" + std::to_string(n);
			break;
		}
	}
	~VirtualDisplay()
	{
		if (pid_ > 0) {
			kill(pid_, SIGTERM);
			exitStatus(pid_);
		}
	}
	// Empty when there is no Xvfb.
	const std::string &name() const { return name_; }

private:
	pid_t pid_ = -1;
	std::string name_;
};

// The top-level window titled `title` on `display`, or 0.
Window findWindow(Display *display, const std::string &title)
{
	Window root = 0, parent = 0, *children = nullptr;
	unsigned n = 0;
	Window found = 0;
	if (XQueryTree(display, DefaultRootWindow(display), &root, &parent, &children, &n)) {
		for (unsigned i = 0; i < n && !found; ++i) {
			char *name = nullptr;
			if (XFetchName(display, children[i], &name) && name) {
				if (title == name)
					found = children[i];
				XFree(name);
			}
		}
		if (children)
			XFree(children);
	}
	return found;
}

// What the window shows, as BGR.
cv::Mat screenshot(Display *display, Window window)
{
	XWindowAttributes a;
	if (!XGetWindowAttributes(display, window, &a))
		return {};
	XImage *image = XGetImage(display, window, 0, 0, static_cast<unsigned>(a.width),
	                          static_cast<unsigned>(a.height), AllPlanes, ZPixmap);
	if (!image)
		return {};
	cv::Mat out(a.height, a.width, CV_8UC3);
	for (int y = 0; y < a.height; ++y)
		for (int x = 0; x < a.width; ++x) {
			const unsigned long p = XGetPixel(image, x, y);
			out.at<cv::Vec3b>(y, x) =
			        cv::Vec3b(static_cast<uint8_t>(p & image->blue_mask),
			                  static_cast<uint8_t>((p & image->green_mask) >> 8),
			                  static_cast<uint8_t>((p & image->red_mask) >> 16));
		}
	XDestroyImage(image);
	return out;
}

int framesOut(const fs::path &stats)
{
	std::ifstream in(stats);
	std::string last;
	for (std::string line; std::getline(in, line);)
		last = line;
	return last.empty() ? 0 : nlohmann::json::parse(last)["frames_out"].get<int>();
}

TEST_F(LiveCli, PreviewShowsTheOutputInAWindowAndClosingItStops)
{
	VirtualDisplay x;
	if (x.name().empty())
		GTEST_SKIP() << "no Xvfb: the preview window cannot be tested";
	const fs::path out = dir_->path() / "preview";
	fs::create_directories(out);
	// Without a display: a clear message.
	EXPECT_EQ(shell("env -u DISPLAY " + live() + " --video " + take("s0002") +
	                " --preview 2> " + (out / "nodisplay").string()),
	          1);
	EXPECT_NE(fileText(out / "nodisplay").find("DISPLAY is not set"), std::string::npos)
	        << fileText(out / "nodisplay");

	// The window shows the frames the other sinks get.
	const std::vector<std::string> common = { kBinary,        "live",
		                                  "--model",      model_.string(),
		                                  "--preview",    "--layout",
		                                  "side-by-side", "--avatar-width",
		                                  "160",          "--avatar-height",
		                                  "120",          "-q" };
	auto run = [&](const std::string &id, const std::string &name) {
		std::vector<std::string> args = common;
		for (const std::string &a :
		     { std::string("--video"), take(id), std::string("--frames"),
		       (out / name).string(), std::string("--stats"),
		       (out / (name + ".json")).string() })
			args.push_back(a);
		return spawnWith(args, { "DISPLAY=" + x.name() });
	};
	const pid_t pid = run("s0009", "shown");
	ASSERT_GT(pid, 0);
	Display *display = XOpenDisplay(x.name().c_str());
	ASSERT_NE(display, nullptr);
	for (int i = 0; i < 400 && framesOut(out / "shown.json") < 20; ++i)
		std::this_thread::sleep_for(std::chrono::milliseconds(25));
	const Window window = findWindow(display, "talkinghead live");
	ASSERT_NE(window, 0u) << "no window titled 'talkinghead live' on " << x.name();
	const cv::Mat shot = screenshot(display, window);
	ASSERT_EQ(exitStatus(pid), 0);
	ASSERT_FALSE(shot.empty());
	// TH_PREVIEW_SCREENSHOT=FILE.png keeps it, to look at.
	if (const char *keep = std::getenv("TH_PREVIEW_SCREENSHOT"))
		cv::imwrite(keep, shot);
	cv::Scalar mean, sd;
	cv::meanStdDev(shot, mean, sd);
	EXPECT_GT(sd[0] + sd[1] + sd[2], 15.0) << "the window is blank";
	double best = 1e9;
	int frames = 0;
	for (const auto &f : fs::directory_iterator(out / "shown")) {
		const cv::Mat png = cv::imread(f.path().string(), cv::IMREAD_COLOR);
		if (png.size() != shot.size())
			continue;
		++frames;
		best = std::min(best, cv::norm(png, shot, cv::NORM_L1) /
		                              static_cast<double>(png.total() * 3));
	}
	EXPECT_GT(frames, 0) << "no PNG frame of the window's size";
	// One of the output frames, to the pixel: the window is drawn one to one.
	EXPECT_LT(best, 0.5) << "mean difference from the nearest output frame";

	// The window's close button ends the run early, the outputs finished.
	const pid_t closing = run("s0002", "closed");
	ASSERT_GT(closing, 0);
	for (int i = 0; i < 400 && framesOut(out / "closed.json") < 10; ++i)
		std::this_thread::sleep_for(std::chrono::milliseconds(25));
	const Window w = findWindow(display, "talkinghead live");
	ASSERT_NE(w, 0u);
	XEvent e{};
	e.xclient.type = ClientMessage;
	e.xclient.window = w;
	e.xclient.message_type = XInternAtom(display, "WM_PROTOCOLS", False);
	e.xclient.format = 32;
	e.xclient.data.l[0] = static_cast<long>(XInternAtom(display, "WM_DELETE_WINDOW", False));
	XSendEvent(display, w, False, NoEventMask, &e);
	XFlush(display);
	EXPECT_EQ(exitStatus(closing), 0);
	XCloseDisplay(display);
	// s0002 is 63 frames at 25 fps: it was closed before its end.
	EXPECT_LT(framesOut(out / "closed.json"), 63);
}

} // namespace
} // namespace th
