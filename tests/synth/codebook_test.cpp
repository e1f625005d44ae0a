#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "huge_claims.h"
#include "platform/htk_label.h"
#include "synth/codebook.h"
#include "synthetic_face.h"
#include "temp_dir.h"
#include "tracking/face_trajectory.h"
#include "write_faults.h"

namespace th {
namespace {

constexpr double kFps = 25;
constexpr int64_t kFirstFrameNs = 3'000'000'000;
constexpr int64_t kAudioLeadNs = 12'000'000; // audio starts 12 ms before the first frame
constexpr double kLead = 0.012;

using PhoneRun = std::pair<Phone, int>; // a phone and its length in frames

// A talker whose face-space value is a fixed target per phone (in standard
// deviations of the model), with small deterministic noise: p, b and m share a
// target up to a little, as do f and v; every other phone has its own.
struct Talker {
	Eigen::MatrixXd target; // kPhoneCount x dims, raw units

	explicit Talker(const FaceModel &model)
	{
		const int ts = model.shape().numParams(), ta = model.appearance().numParams();
		Eigen::VectorXd sd(ts + ta);
		sd << model.shape().variances().cwiseSqrt(),
		        model.appearance().variances().cast<double>().cwiseSqrt();
		std::mt19937 rng(11);
		std::normal_distribution<double> n(0, 1);
		target.resize(kPhoneCount, ts + ta);
		for (int p = 0; p < kPhoneCount; ++p)
			for (int k = 0; k < ts + ta; ++k)
				target(p, k) = n(rng) * sd[k];
		const Eigen::RowVectorXd bilabial = target.row(phoneIndex(Phone::P));
		const Eigen::RowVectorXd labiodental = target.row(phoneIndex(Phone::F));
		for (Phone p : { Phone::B, Phone::M })
			target.row(phoneIndex(p)) = bilabial + 0.05 * target.row(phoneIndex(p));
		target.row(phoneIndex(Phone::V)) =
		        labiodental + 0.05 * target.row(phoneIndex(Phone::V));
	}
};

// The take's frames on the audio clock: kLead + i / fps.
double frameTime(int i, double fps = kFps)
{
	return kLead + i / fps;
}

struct TakeSpec {
	std::string id;
	std::vector<PhoneRun> phones;
	bool labels = true;
	bool params = true;
	double lastLabelOverrun = 1.0; // frames the last label ends after the last frame
};

int frameCount(const TakeSpec &t)
{
	int n = 0;
	for (const PhoneRun &r : t.phones)
		n += r.second;
	return n;
}

std::vector<Label> takeLabels(const TakeSpec &t, double fps = kFps)
{
	std::vector<Label> labels;
	int f = 0;
	for (size_t i = 0; i < t.phones.size(); ++i) {
		Label l;
		l.start = i == 0 ? 0 : labels.back().end;
		f += t.phones[i].second;
		const double end = i + 1 == t.phones.size()
		                           ? frameTime(f - 1, fps) + t.lastLabelOverrun / fps
		                           : frameTime(f, fps);
		l.end = std::llround(end * kHtkUnitsPerSecond);
		l.name = std::string(phoneName(t.phones[i].first));
		labels.push_back(l);
	}
	return labels;
}

FaceTrajectory takeTrajectory(const TakeSpec &t, const FaceModel &model, const Talker &talker,
                              double fps = kFps)
{
	const int ts = model.shape().numParams(), ta = model.appearance().numParams();
	FaceTrajectory traj;
	traj.modelFingerprint = model.fingerprint();
	traj.fps = fps;
	traj.resize(static_cast<size_t>(frameCount(t)), ts, ta);
	// Coarticulation: a phone is pulled towards its neighbours, labial ones (whose
	// lips are committed) much less than the others, as in real speech.
	auto pull = [](Phone p) {
		switch (p) {
		case Phone::P:
		case Phone::B:
		case Phone::M:
		case Phone::F:
		case Phone::V:
			return 0.1;
		default:
			return 0.4;
		}
	};
	int row = 0;
	for (size_t j = 0; j < t.phones.size(); ++j) {
		const Phone p = t.phones[j].first;
		const Phone left = j == 0 ? Phone::Sil : t.phones[j - 1].first;
		const Phone right = j + 1 == t.phones.size() ? Phone::Sil : t.phones[j + 1].first;
		const Eigen::RowVectorXd context = 0.5 * (talker.target.row(phoneIndex(left)) +
		                                          talker.target.row(phoneIndex(right)));
		const Eigen::RowVectorXd value =
		        (1 - pull(p)) * talker.target.row(phoneIndex(p)) + pull(p) * context;
		for (int i = 0; i < t.phones[j].second; ++i, ++row) {
			FaceEncoding e;
			const Eigen::RowVectorXd v = value * (1 + 0.02 * std::sin(row * 1.7));
			e.bs = v.head(ts).transpose();
			e.ba = v.tail(ta).transpose();
			e.pose = { 0.1 + 0.001 * row, -0.02, 30.0 + row, 20 };
			traj.set(static_cast<size_t>(row), row, 0.9f, e);
		}
	}
	return traj;
}

void writeTakes(const fs::path &dir, const FaceModel &model, const Talker &talker,
                const std::vector<TakeSpec> &takes, double fps = kFps)
{
	Result<Corpus> corpus = fs::exists(dir / "corpus.json") ? Corpus::open(dir) : [&] {
		CorpusInfo info;
		info.width = 32;
		info.height = 24;
		info.fps = fps;
		info.audioRate = 0;
		info.speaker = "codebook test";
		return Corpus::create(dir, info);
	}();
	ASSERT_TRUE(corpus) << corpus.error().message();
	const cv::Mat blank(24, 32, CV_8UC3, cv::Scalar(90, 90, 90));
	for (const TakeSpec &t : takes) {
		TakeInfo info;
		info.id = t.id;
		info.transcript = "test";
		info.source = "test";
		Result<std::unique_ptr<TakeWriter>> w = TakeWriter::begin(*corpus, info);
		ASSERT_TRUE(w) << w.error().message();
		for (int i = 0; i < frameCount(t); ++i)
			ASSERT_TRUE((*w)->writeFrame(
			        blank,
			        kFirstFrameNs + static_cast<int64_t>(std::llround(i * 1e9 / fps))));
		(*w)->setAudioStartNs(kFirstFrameNs - kAudioLeadNs);
		Status s = (*w)->commit();
		ASSERT_TRUE(s) << s.error().message();
		const fs::path take = corpus->takeDir(t.id);
		if (t.labels) {
			ASSERT_TRUE(writeHtkLabels(take / "phones.lab", takeLabels(t, fps)));
		}
		if (t.params) {
			ASSERT_TRUE(writeFaceTrajectory(take / "track.params",
			                                takeTrajectory(t, model, talker, fps)));
		}
	}
}

// Sentences over a small phone inventory, each phone once per take in a shuffled
// order, so that every phone is seen in several contexts.
constexpr int kPhonesPerTake = 13; // 11 + sil at both ends

std::vector<TakeSpec> sentences(int count, int first = 0)
{
	std::vector<Phone> inventory = { Phone::P, Phone::B,  Phone::M,  Phone::F,
		                         Phone::V, Phone::Aa, Phone::Iy, Phone::Uw,
		                         Phone::S, Phone::T,  Phone::K };
	std::vector<TakeSpec> out;
	std::mt19937 rng(static_cast<unsigned>(100 + first));
	for (int i = first; i < first + count; ++i) {
		TakeSpec t;
		t.id = "t" + std::to_string(100 + i);
		t.phones.push_back({ Phone::Sil, 4 });
		std::shuffle(inventory.begin(), inventory.end(), rng);
		for (Phone p : inventory)
			t.phones.push_back({ p, 3 + static_cast<int>(rng() % 4) });
		t.phones.push_back({ Phone::Sil, 3 });
		out.push_back(t);
	}
	return out;
}

Codebook buildOrDie(const fs::path &dir, const FaceModel &model,
                    CodebookBuildReport *report = nullptr)
{
	Result<Corpus> corpus = Corpus::open(dir);
	EXPECT_TRUE(corpus) << corpus.error().message();
	Result<Codebook> cb = Codebook::build(*corpus, model, {}, report);
	EXPECT_TRUE(cb) << cb.error().message();
	return cb ? std::move(*cb) : Codebook{};
}

void expectSameCodebook(const Codebook &a, const Codebook &b)
{
	EXPECT_EQ(a.modelFingerprint(), b.modelFingerprint());
	EXPECT_EQ(a.fps(), b.fps());
	EXPECT_EQ(a.shapeParams(), b.shapeParams());
	EXPECT_EQ(a.appearanceParams(), b.appearanceParams());
	ASSERT_EQ(a.takes().size(), b.takes().size());
	for (size_t t = 0; t < a.takes().size(); ++t) {
		const CodebookTake &x = a.takes()[t], &y = b.takes()[t];
		EXPECT_EQ(x.id, y.id);
		EXPECT_EQ(x.firstSegment, y.firstSegment);
		EXPECT_EQ(x.segmentCount, y.segmentCount);
		EXPECT_EQ(x.frames, y.frames);
		EXPECT_EQ(x.trajectory.times(), y.trajectory.times());
		EXPECT_EQ(x.trajectory.values(), y.trajectory.values());
		EXPECT_EQ(x.trajectory.tangents(), y.trajectory.tangents());
	}
	ASSERT_EQ(a.segments().size(), b.segments().size());
	for (size_t s = 0; s < a.segments().size(); ++s) {
		const PhoneSegment &x = a.segments()[s], &y = b.segments()[s];
		EXPECT_EQ(x.take, y.take);
		EXPECT_EQ(x.index, y.index);
		EXPECT_EQ(x.phone, y.phone);
		EXPECT_EQ(x.start, y.start);
		EXPECT_EQ(x.end, y.end);
	}
	for (Phone p : allPhones()) {
		const std::span<const int32_t> x = a.segmentsOf(p), y = b.segmentsOf(p);
		EXPECT_TRUE(std::equal(x.begin(), x.end(), y.begin(), y.end()));
	}
	EXPECT_EQ(a.observationSamples(), b.observationSamples());
	EXPECT_EQ(a.similarity().distances(), b.similarity().distances());
	EXPECT_EQ(a.similarity().similarities(), b.similarity().similarities());
	EXPECT_EQ(a.similarity().variability(), b.similarity().variability());
	EXPECT_EQ(a.similarity().weights(), b.similarity().weights());
	EXPECT_EQ(a.similarity().gamma(), b.similarity().gamma());
	EXPECT_EQ(a.mean(), b.mean());
	EXPECT_EQ(a.stdDev(), b.stdDev());
	EXPECT_EQ(a.meanPose().a, b.meanPose().a);
	EXPECT_EQ(a.meanPose().tx, b.meanPose().tx);
	EXPECT_EQ(a.modelVariances(), b.modelVariances());
}

class CodebookTest : public ::testing::Test
{
protected:
	const FaceModel &model = test::syntheticModel();
	Talker talker{ model };
	test::TempDir tmp;
	fs::path corpusDir = tmp / "corpus";
};

TEST_F(CodebookTest, BuildsCurvesSegmentsAndStatistics)
{
	const std::vector<TakeSpec> takes = sentences(6);
	writeTakes(corpusDir, model, talker, takes);
	CodebookBuildReport report;
	const Codebook cb = buildOrDie(corpusDir, model, &report);
	EXPECT_EQ(report.takesAdded, 6);
	EXPECT_EQ(report.segmentsAdded, 6 * kPhonesPerTake);
	EXPECT_EQ(report.labelsClamped, 6); // every last label ends one frame after its frame
	EXPECT_EQ(cb.fps(), kFps);
	EXPECT_EQ(cb.modelFingerprint(), model.fingerprint());
	EXPECT_EQ(cb.shapeParams(), model.shape().numParams());
	EXPECT_EQ(cb.appearanceParams(), model.appearance().numParams());
	EXPECT_TRUE(cb.checkModel(model, "x"));
	ASSERT_EQ(cb.takes().size(), 6u);
	ASSERT_EQ(cb.segments().size(), 6u * kPhonesPerTake);

	// Curves on the audio clock through every frame's (b_s, b_a).
	const FaceTrajectory traj = takeTrajectory(takes[2], model, talker);
	const HermiteTrajectory &h = cb.trajectory(2);
	EXPECT_EQ(cb.takes()[2].id, takes[2].id);
	EXPECT_EQ(h.dims(), cb.dims());
	ASSERT_EQ(h.nodes(), traj.frames());
	for (size_t r = 0; r < traj.frames(); ++r) {
		EXPECT_NEAR(h.times()[r], frameTime(static_cast<int>(r)), 1e-9);
		const Eigen::VectorXd v = h(h.times()[r]);
		EXPECT_NEAR((v.head(cb.shapeParams()) -
		             traj.bs.row(static_cast<Eigen::Index>(r)).transpose())
		                    .cwiseAbs()
		                    .maxCoeff(),
		            0, 1e-12);
		EXPECT_NEAR((v.tail(cb.appearanceParams()) -
		             traj.ba.row(static_cast<Eigen::Index>(r)).transpose())
		                    .cwiseAbs()
		                    .maxCoeff(),
		            0, 1e-9);
	}

	// Segments: the labels, in order, with their positions and context.
	const std::vector<Label> labels = takeLabels(takes[2]);
	const CodebookTake &t2 = cb.takes()[2];
	ASSERT_EQ(t2.segmentCount, kPhonesPerTake);
	for (int i = 0; i < kPhonesPerTake; ++i) {
		const PhoneSegment &s = cb.segments()[static_cast<size_t>(t2.firstSegment + i)];
		EXPECT_EQ(s.take, 2);
		EXPECT_EQ(s.index, i);
		EXPECT_EQ(phoneName(s.phone), labels[static_cast<size_t>(i)].name);
		EXPECT_EQ(s.start, labels[static_cast<size_t>(i)].startSeconds());
		EXPECT_EQ(s.end, labels[static_cast<size_t>(i)].endSeconds());
		const size_t at = static_cast<size_t>(t2.firstSegment + i);
		EXPECT_EQ(cb.contextPhone(at, 0), s.phone);
		EXPECT_EQ(cb.contextPhone(at, -1),
		          i == 0 ? Phone::Sil : takes[2].phones[static_cast<size_t>(i - 1)].first);
		EXPECT_EQ(cb.contextPhone(at, 1),
		          i == kPhonesPerTake - 1
		                  ? Phone::Sil
		                  : takes[2].phones[static_cast<size_t>(i + 1)].first);
	}
	EXPECT_EQ(cb.contextPhone(static_cast<size_t>(t2.firstSegment), -3), Phone::Sil);
	size_t total = 0;
	for (Phone p : allPhones()) {
		for (int32_t s : cb.segmentsOf(p))
			EXPECT_EQ(cb.segments()[static_cast<size_t>(s)].phone, p);
		total += cb.segmentsOf(p).size();
		EXPECT_EQ(static_cast<int>(cb.segmentsOf(p).size()),
		          cb.similarity().observations(p));
	}
	EXPECT_EQ(total, 6u * kPhonesPerTake);

	// Statistics over every frame.
	Eigen::VectorXd sum = Eigen::VectorXd::Zero(cb.dims()), sq = sum;
	double poseA = 0;
	int frames = 0;
	for (const TakeSpec &t : takes) {
		const FaceTrajectory f = takeTrajectory(t, model, talker);
		for (size_t r = 0; r < f.frames(); ++r, ++frames) {
			Eigen::VectorXd v(cb.dims());
			v << f.bs.row(static_cast<Eigen::Index>(r)).transpose(),
			        f.ba.row(static_cast<Eigen::Index>(r)).transpose();
			sum += v;
			sq += v.cwiseAbs2();
			poseA += f.pose(static_cast<Eigen::Index>(r), 0);
		}
	}
	const Eigen::VectorXd mean = sum / frames;
	const Eigen::VectorXd sd = (sq / frames - mean.cwiseAbs2()).cwiseSqrt();
	EXPECT_NEAR((cb.mean() - mean).cwiseAbs().maxCoeff(), 0, 1e-9);
	EXPECT_NEAR(((cb.stdDev() - sd).array() / sd.array()).abs().maxCoeff(), 0, 1e-6);
	EXPECT_NEAR(cb.meanPose().a, poseA / frames, 1e-12);
	EXPECT_NEAR(cb.meanPose().ty, 20, 1e-12);
}

TEST_F(CodebookTest, SimilarityFindsThePhonesThatLookAlike)
{
	writeTakes(corpusDir, model, talker, sentences(16));
	const Codebook cb = buildOrDie(corpusDir, model);
	const SimilarityMatrix &s = cb.similarity();
	for (Phone p : { Phone::P, Phone::B, Phone::M }) {
		std::vector<RankedPhone> top = s.mostSimilar(p, 2);
		ASSERT_EQ(top.size(), 2u);
		for (const RankedPhone &r : top)
			EXPECT_TRUE(r.phone == Phone::P || r.phone == Phone::B ||
			            r.phone == Phone::M)
			        << phoneName(p) << " -> " << phoneName(r.phone);
	}
	EXPECT_EQ(s.mostSimilar(Phone::F, 1).at(0).phone, Phone::V);
	EXPECT_EQ(s.mostSimilar(Phone::V, 1).at(0).phone, Phone::F);
	EXPECT_FALSE(s.observed(Phone::Zh));
	EXPECT_EQ(s.S(Phone::Zh, Phone::P), 0.0);
	// The observations are the curves at five equidistant points of each segment.
	const PhoneSegment &seg = cb.segments()[5];
	const Eigen::VectorXd mid =
	        cb.trajectory(static_cast<size_t>(seg.take))(0.5 * (seg.start + seg.end));
	for (int k = 0; k < cb.dims(); ++k)
		EXPECT_EQ(cb.observationSamples()(5, k * kSimilaritySamples + 2), mid[k]);

	// Other options recompute from the stored observations.
	Codebook other = cb;
	SimilarityOptions o;
	o.gamma = 3;
	o.variability = VariabilityWeight::None;
	ASSERT_TRUE(other.setSimilarityOptions(o));
	EXPECT_EQ(other.similarity().gamma(), 3);
	EXPECT_NE(other.similarity().similarities(), cb.similarity().similarities());
}

TEST_F(CodebookTest, SkipsTakesWithoutLabelsOrParams)
{
	std::vector<TakeSpec> takes = sentences(4);
	takes[1].labels = false;
	takes[3].params = false;
	writeTakes(corpusDir, model, talker, takes);
	CodebookBuildReport report;
	const Codebook cb = buildOrDie(corpusDir, model, &report);
	EXPECT_EQ(report.takesAdded, 2);
	EXPECT_EQ(report.takesWithoutLabels, 1);
	EXPECT_EQ(report.takesWithoutParams, 1);
	ASSERT_EQ(report.warnings.size(), 2u);
	EXPECT_NE(report.warnings[0].find(takes[1].id), std::string::npos);
	EXPECT_NE(report.warnings[1].find(takes[3].id), std::string::npos);
	ASSERT_EQ(cb.takes().size(), 2u);
	EXPECT_EQ(cb.takes()[1].id, takes[2].id);
	EXPECT_EQ(cb.segments()[static_cast<size_t>(cb.takes()[1].firstSegment)].take, 1);

	// With other file names nothing is usable: an error, not an empty codebook.
	CodebookOptions names;
	names.labelsName = "aligned.lab";
	Result<Codebook> none = Codebook::build(*Corpus::open(corpusDir), model, names);
	ASSERT_FALSE(none);
	EXPECT_NE(none.error().message().find("aligned.lab"), std::string::npos);
}

TEST_F(CodebookTest, RefusesTrajectoriesOfAnotherModel)
{
	std::vector<TakeSpec> takes = sentences(2);
	writeTakes(corpusDir, model, talker, takes);
	const fs::path params = corpusDir / "takes" / takes[1].id / "track.params";
	FaceTrajectory t = *readFaceTrajectory(params);
	t.modelFingerprint ^= 1;
	ASSERT_TRUE(writeFaceTrajectory(params, t));
	Result<Codebook> cb = Codebook::build(*Corpus::open(corpusDir), model);
	ASSERT_FALSE(cb);
	EXPECT_NE(cb.error().message().find(params.string()), std::string::npos)
	        << cb.error().message();
	EXPECT_NE(cb.error().message().find("another face model"), std::string::npos);
}

TEST_F(CodebookTest, LabelsPastTheTrajectory)
{
	// Up to one frame after the last frame is the last frame's own time: accepted.
	std::vector<TakeSpec> ok = sentences(1);
	ok[0].lastLabelOverrun = 0.5;
	writeTakes(corpusDir, model, talker, ok);
	CodebookBuildReport report;
	buildOrDie(corpusDir, model, &report);
	EXPECT_EQ(report.labelsClamped, 1);

	// More is refused, naming the label file.
	std::vector<TakeSpec> late = sentences(1, 1);
	late[0].lastLabelOverrun = 1.6;
	writeTakes(corpusDir, model, talker, late);
	Result<Codebook> cb = Codebook::build(*Corpus::open(corpusDir), model);
	ASSERT_FALSE(cb);
	const fs::path lab = corpusDir / "takes" / late[0].id / "phones.lab";
	EXPECT_NE(cb.error().message().find(lab.string()), std::string::npos)
	        << cb.error().message();
	EXPECT_NE(cb.error().message().find("more than one frame"), std::string::npos);

	// A phone outside the phone set.
	std::vector<Label> labels = takeLabels(late[0]);
	labels.back().end = std::llround((frameTime(frameCount(late[0]) - 1) + 0.01) * 1e7);
	labels[2].name = "xx";
	ASSERT_TRUE(writeHtkLabels(lab, labels));
	cb = Codebook::build(*Corpus::open(corpusDir), model);
	ASSERT_FALSE(cb);
	EXPECT_NE(cb.error().message().find("'xx'"), std::string::npos) << cb.error().message();
}

TEST_F(CodebookTest, LeavesOutLowConfidenceFrames)
{
	std::vector<TakeSpec> takes = sentences(1);
	writeTakes(corpusDir, model, talker, takes);
	const fs::path params = corpusDir / "takes" / takes[0].id / "track.params";
	FaceTrajectory t = *readFaceTrajectory(params);
	t.confidence[5] = 0.1f;
	t.confidence[6] = 0.2f;
	ASSERT_TRUE(writeFaceTrajectory(params, t));
	CodebookOptions o;
	o.minConfidence = 0.5;
	CodebookBuildReport report;
	Result<Codebook> cb = Codebook::build(*Corpus::open(corpusDir), model, o, &report);
	ASSERT_TRUE(cb) << cb.error().message();
	EXPECT_EQ(report.framesDropped, 2);
	EXPECT_EQ(cb->trajectory(0).nodes(), t.frames() - 2);
	EXPECT_EQ(cb->takes()[0].frames, static_cast<int64_t>(t.frames() - 2));
}

TEST_F(CodebookTest, SkipsATakeTheTrackerLostThroughout)
{
	std::vector<TakeSpec> takes = sentences(2);
	writeTakes(corpusDir, model, talker, takes);
	const fs::path params = corpusDir / "takes" / takes[0].id / "track.params";
	FaceTrajectory t = *readFaceTrajectory(params);
	std::fill(t.confidence.begin(), t.confidence.end(), 0.1f);
	ASSERT_TRUE(writeFaceTrajectory(params, t));
	CodebookBuildReport report;
	const Codebook cb = buildOrDie(corpusDir, model, &report);
	EXPECT_EQ(report.takesAdded, 1);
	EXPECT_EQ(report.takesLost, 1);
	ASSERT_EQ(report.warnings.size(), 1u);
	EXPECT_NE(report.warnings[0].find(takes[0].id), std::string::npos);
	EXPECT_NE(report.warnings[0].find("lost the face throughout"), std::string::npos)
	        << report.warnings[0];
	ASSERT_EQ(cb.takes().size(), 1u);
	EXPECT_EQ(cb.takes()[0].id, takes[1].id);
}

TEST_F(CodebookTest, SaveLoadRoundTrip)
{
	writeTakes(corpusDir, model, talker, sentences(4));
	const Codebook cb = buildOrDie(corpusDir, model);
	const fs::path file = tmp / "c.codebook";
	ASSERT_TRUE(cb.save(file));
	Result<Codebook> back = Codebook::load(file);
	ASSERT_TRUE(back) << back.error().message();
	expectSameCodebook(cb, *back);
	EXPECT_EQ(back->similarityOptions().units, cb.similarityOptions().units);
	EXPECT_EQ(back->similarityOptions().variability, cb.similarityOptions().variability);
	EXPECT_TRUE(back->checkModel(model, file.string()));
}

TEST_F(CodebookTest, RefusesCorruptAndForeignFiles)
{
	const std::vector<TakeSpec> takes = sentences(2);
	writeTakes(corpusDir, model, talker, takes);
	const Codebook cb = buildOrDie(corpusDir, model);
	const fs::path file = tmp / "c.codebook";
	ASSERT_TRUE(cb.save(file));
	const std::string bytes = test::readText(file);

	auto refused = [](const fs::path &p, const char *what) {
		Result<Codebook> r = Codebook::load(p);
		ASSERT_FALSE(r) << what;
		EXPECT_NE(r.error().message().find(p.string()), std::string::npos)
		        << what << ": " << r.error().message();
	};
	std::string flipped = bytes;
	flipped[bytes.size() / 2] = static_cast<char>(flipped[bytes.size() / 2] ^ 0x40);
	test::writeText(tmp / "flipped.codebook", flipped);
	refused(tmp / "flipped.codebook", "a flipped byte");
	test::writeText(tmp / "short.codebook", bytes.substr(0, bytes.size() - 100));
	refused(tmp / "short.codebook", "truncated");
	refused(corpusDir / "takes" / takes[0].id / "track.params", "a trajectory file");
	refused(tmp / "missing.codebook", "no file");
	test::writeText(tmp / "text.codebook", "THCODEBK but not really a codebook\n");
	refused(tmp / "text.codebook", "text");

	// Another model's codebook: checkModel names the file.
	FaceModelOptions o = test::syntheticModelOptions();
	o.shape.maxComponents = 2;
	const test::FaceSet faces = test::trainingFaces();
	Result<FaceModel> other = FaceModel::train(faces.images, faces.shapes, o);
	ASSERT_TRUE(other) << other.error().message();
	const Status s = cb.checkModel(*other, file.string());
	ASSERT_FALSE(s);
	EXPECT_NE(s.error().message().find(file.string()), std::string::npos);
	EXPECT_NE(s.error().message().find("another face model"), std::string::npos);
	Codebook copy = cb;
	EXPECT_FALSE(copy.addTakes(*Corpus::open(corpusDir), *other));
}

TEST_F(CodebookTest, AddingTakesEqualsAFullBuild)
{
	const std::vector<TakeSpec> first = sentences(3), second = sentences(3, 3);
	writeTakes(corpusDir, model, talker, first);
	const fs::path file = tmp / "part.codebook";
	ASSERT_TRUE(buildOrDie(corpusDir, model).save(file));

	writeTakes(corpusDir, model, talker, second);
	const Codebook full = buildOrDie(corpusDir, model);

	// The old takes' files are gone: adding must not read them again.
	for (const TakeSpec &t : first) {
		fs::remove(corpusDir / "takes" / t.id / "track.params");
		fs::remove(corpusDir / "takes" / t.id / "phones.lab");
	}
	Result<Codebook> grown = Codebook::load(file);
	ASSERT_TRUE(grown) << grown.error().message();
	CodebookBuildReport report;
	Status s = grown->addTakes(*Corpus::open(corpusDir), model, {}, &report);
	ASSERT_TRUE(s) << s.error().message();
	EXPECT_EQ(report.takesAlreadyPresent, 3);
	EXPECT_EQ(report.takesAdded, 3);
	expectSameCodebook(full, *grown);

	// Adding again changes nothing.
	CodebookBuildReport again;
	ASSERT_TRUE(grown->addTakes(*Corpus::open(corpusDir), model, {}, &again));
	EXPECT_EQ(again.takesAdded, 0);
	EXPECT_EQ(again.takesAlreadyPresent, 6);
	expectSameCodebook(full, *grown);
}

TEST_F(CodebookTest, AddingTakesFailsWithoutChangingTheCodebook)
{
	writeTakes(corpusDir, model, talker, sentences(2));
	Codebook cb = buildOrDie(corpusDir, model);
	const Codebook before = cb;

	// A corpus at another frame rate.
	const fs::path fast = tmp / "fast";
	std::vector<TakeSpec> other = sentences(1, 5);
	writeTakes(fast, model, talker, other, 50);
	Status s = cb.addTakes(*Corpus::open(fast), model);
	ASSERT_FALSE(s);
	EXPECT_NE(s.error().message().find("fps"), std::string::npos);

	// A bad take among good ones: nothing of the good ones is added either.
	std::vector<TakeSpec> more = sentences(2, 2);
	more[1].lastLabelOverrun = 3;
	writeTakes(corpusDir, model, talker, more);
	s = cb.addTakes(*Corpus::open(corpusDir), model);
	ASSERT_FALSE(s);
	EXPECT_NE(s.error().message().find(more[1].id), std::string::npos);
	expectSameCodebook(before, cb);

	// Only the named takes.
	const std::string ids[] = { more[0].id };
	ASSERT_TRUE(cb.addTakes(*Corpus::open(corpusDir), model, ids));
	EXPECT_EQ(cb.takes().size(), 3u);
	EXPECT_EQ(cb.takes().back().id, more[0].id);
}

TEST_F(CodebookTest, BuildsFromTheNamedTakesOnly)
{
	const std::vector<TakeSpec> all = sentences(4);
	writeTakes(corpusDir, model, talker, all);
	const std::vector<std::string> some{ all[3].id, all[1].id };
	Result<Corpus> corpus = Corpus::open(corpusDir);
	ASSERT_TRUE(corpus);
	Result<Codebook> partial = Codebook::build(*corpus, model, some);
	ASSERT_TRUE(partial) << partial.error().message();
	ASSERT_EQ(partial->takes().size(), 2u);
	std::vector<std::string> ids;
	for (const CodebookTake &t : partial->takes())
		ids.push_back(t.id);
	std::sort(ids.begin(), ids.end());
	EXPECT_EQ(ids, (std::vector<std::string>{ all[1].id, all[3].id }));

	// The same takes added to a codebook of nothing give the same codebook.
	Result<Codebook> one = Codebook::build(*corpus, model, std::span(some).first(1));
	ASSERT_TRUE(one);
	ASSERT_TRUE(one->addTakes(*corpus, model, std::span(some).last(1)));
	expectSameCodebook(*partial, *one);
}

TEST_F(CodebookTest, SaveSurvivesWriteFaults)
{
	writeTakes(corpusDir, model, talker, sentences(3));
	const Codebook cb = buildOrDie(corpusDir, model);
	test::checkWriteFaults(tmp / "out" / "c.codebook",
	                       [&](const fs::path &p) { return cb.save(p); });
}

TEST_F(CodebookTest, AFileClaimingGigabytesIsRefusedBeforeAllocating)
{
	writeTakes(corpusDir, model, talker, sentences(3));
	const fs::path file = tmp / "c.codebook";
	ASSERT_TRUE(buildOrDie(corpusDir, model).save(file));
	test::expectArrayClaimRefused(file, [](const fs::path &p) {
		auto loaded = Codebook::load(p);
		return loaded ? Status() : Status(loaded.error());
	});
}

} // namespace
} // namespace th
