#pragma once

// The synthesis codebook of Sections 4, 4.1 and 4.2: from a tracked and
// phonetically labelled corpus, each take's (b_s, b_a) trajectory as a
// continuous Hermite curve, the phone segments that index those curves, and the
// phoneme similarity matrix. One versioned, checksummed file (platform/array_file.h,
// magic "THCODEBK") that names the face model it was made with.
//
// Face space here is (b_s, b_a) concatenated: dimension k < t_s is shape
// parameter k, dimension t_s + k is appearance parameter k. Pose is not part of
// face space; the codebook keeps the corpus's mean pose so synthesis can place
// the face.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "capture/corpus.h"
#include "capture/corpus_layout.h"
#include "platform/error.h"
#include "platform/file.h"
#include "synth/hermite_trajectory.h"
#include "synth/similarity_matrix.h"
#include "synth/speech/phone_set.h"
#include "tracking/face_model.h"
#include "tracking/face_tracker.h"
#include "tracking/similarity_transform.h"

namespace th {

struct CodebookOptions {
	std::string labelsName = corpus_file::kPhones;      // label file in each take folder
	std::string paramsName = corpus_file::kTrackParams; // trajectory file in each take folder
	// Frames the tracker fitted with less confidence than this are left out of the
	// curve (the Hermite curve bridges them): by default the tracker's own threshold
	// for a lost fit, so lost fits enter neither the codebook nor its references;
	// 0 keeps every frame.
	double minConfidence = TrackerOptions{}.minConfidence;
	SimilarityOptions similarity;
};

// One phone of one take: the unit the synthesiser selects (Section 4.1).
struct PhoneSegment {
	int32_t take = 0;  // index into Codebook::takes()
	int32_t index = 0; // position in the take's label sequence (0 = first label)
	Phone phone = Phone::Sil;
	// Seconds on the take's audio clock (its trajectory's clock), as labelled. A
	// segment may start before the first frame (audio that began before the video)
	// and the last may end up to one frame after the last frame's timestamp (that
	// frame is shown for one frame period); the curve holds its end values there.
	double start = 0;
	double end = 0;
	double duration() const { return end - start; }
};

struct CodebookTake {
	std::string id;               // the take's id in its corpus
	HermiteTrajectory trajectory; // dims t_s + t_a
	int32_t firstSegment = 0; // its segments are [firstSegment, firstSegment + segmentCount)
	int32_t segmentCount = 0;
	int64_t frames = 0; // frames the curve was fitted through
};

// What a build or an addTakes did, for the command to print.
struct CodebookBuildReport {
	int takesAdded = 0;
	int takesAlreadyPresent = 0; // addTakes: ids the codebook had (not reread)
	int takesWithoutParams = 0;  // skipped with a warning
	int takesWithoutLabels = 0;  // skipped with a warning
	int takesLost = 0;           // no confident frame: skipped with a warning
	int segmentsAdded = 0;
	int labelsClamped = 0; // labels ending up to one frame past the trajectory
	int framesDropped = 0; // below minConfidence
	std::vector<std::string> warnings;
};

class Codebook
{
public:
	static constexpr const char *kMagic = "THCODEBK";
	static constexpr uint32_t kVersion = 1;

	Codebook() = default;

	// Every take of the corpus with a trajectory and labels. Refuses trajectories
	// made with another model, labels that end more than one frame after the
	// trajectory's last frame, unknown phone names, and a corpus where no take is
	// usable; skips (and counts) takes without a label or trajectory file.
	static Result<Codebook> build(const Corpus &corpus, const FaceModel &model,
	                              const CodebookOptions &options = {},
	                              CodebookBuildReport *report = nullptr);
	// Only the named takes of the corpus (a held-out test leaves some out).
	static Result<Codebook> build(const Corpus &corpus, const FaceModel &model,
	                              std::span<const std::string> takeIds,
	                              const CodebookOptions &options = {},
	                              CodebookBuildReport *report = nullptr);

	// Adds the corpus's takes whose ids the codebook does not have yet, then
	// recomputes the similarity matrix from the stored observations (old takes
	// are not reread). The model must be the codebook's (fingerprint) and the
	// corpus's frame rate its frame rate. On error the codebook is unchanged.
	// Uses the label/params names and minConfidence of `options`; the similarity
	// options stay the codebook's.
	Status addTakes(const Corpus &corpus, const FaceModel &model,
	                const CodebookOptions &options = {}, CodebookBuildReport *report = nullptr);
	// Only the named takes (ids already present are counted and skipped).
	Status addTakes(const Corpus &corpus, const FaceModel &model,
	                std::span<const std::string> takeIds, const CodebookOptions &options = {},
	                CodebookBuildReport *report = nullptr);

	static Result<Codebook> load(const fs::path &path);
	Status save(const fs::path &path) const; // atomic

	// A codebook made with another model is refused with a message naming `path`.
	Status checkModel(const FaceModel &model, const std::string &path) const;

	uint32_t modelFingerprint() const { return fingerprint_; }
	double fps() const { return fps_; }
	int shapeParams() const { return shapeParams_; }           // t_s
	int appearanceParams() const { return appearanceParams_; } // t_a
	int dims() const { return shapeParams_ + appearanceParams_; }
	// Mean pose over every frame of every take (a, b, tx, ty averaged).
	SimilarityTransform meanPose() const;
	// Per face-space dimension over every frame of every take (population).
	Eigen::VectorXd mean() const;
	Eigen::VectorXd stdDev() const;
	// The model's eigenvalues per dimension (shape then appearance).
	const Eigen::VectorXd &modelVariances() const { return modelVariances_; }

	const std::vector<CodebookTake> &takes() const { return takes_; }
	const HermiteTrajectory &trajectory(size_t take) const { return takes_[take].trajectory; }
	const std::vector<PhoneSegment> &segments() const { return segments_; }
	// Indices into segments() of every observation of `phone`, in take order.
	std::span<const int32_t> segmentsOf(Phone phone) const
	{
		return byPhone_[static_cast<size_t>(phoneIndex(phone))];
	}
	// The phone `offset` labels away from segment `segment` in its take (-1: left
	// neighbour, +1: right); sil beyond either end of the take.
	Phone contextPhone(size_t segment, int offset) const;

	const SimilarityMatrix &similarity() const { return similarity_; }
	// Recompute the matrix with other options (from the stored observations).
	Status setSimilarityOptions(const SimilarityOptions &options);
	const SimilarityOptions &similarityOptions() const { return similarity_.options(); }

	// Every observation's five samples (segments() x dims * kSimilaritySamples,
	// raw units, parameter-major): what the similarity matrix is computed from.
	const Eigen::MatrixXd &observationSamples() const { return samples_; }

private:
	Status addFrom(const Corpus &corpus, const FaceModel &model,
	               std::span<const std::string> takeIds, const CodebookOptions &options,
	               CodebookBuildReport *report);
	Status recomputeSimilarity(const SimilarityOptions &options);
	ParameterSpace space() const;
	void index();

	uint32_t fingerprint_ = 0;
	double fps_ = 0;
	int shapeParams_ = 0;
	int appearanceParams_ = 0;
	Eigen::VectorXd modelVariances_;
	// Running sums over every frame, so adding takes updates the statistics.
	int64_t statFrames_ = 0;
	Eigen::VectorXd sum_;   // dims
	Eigen::VectorXd sumSq_; // dims
	Eigen::Vector4d poseSum_ = Eigen::Vector4d::Zero();

	std::vector<CodebookTake> takes_;
	std::vector<PhoneSegment> segments_;
	std::array<std::vector<int32_t>, kPhoneCount> byPhone_;
	Eigen::MatrixXd samples_; // segments x dims * kSimilaritySamples
	SimilarityMatrix similarity_;
};

} // namespace th
