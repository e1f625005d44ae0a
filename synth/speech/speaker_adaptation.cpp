#include "synth/speech/speaker_adaptation.h"

#include <bit>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "capture/corpus_layout.h"
#include "platform/htk_label.h"
#include "platform/log.h"
#include "platform/scoped_directory.h"
#include "platform/subprocess.h"
#include "platform/wav.h"
#include "synth/speech/phone_set.h"
#include "synth/speech/pocketsphinx_decoder.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(SpeakerAdaptation)

namespace {

constexpr const char *kAdaptationFile = "adaptation.json";
constexpr const char *kAdaptationFormat = "talkinghead-adapted-acoustic-model";
constexpr int kModelRate = 16000; // the en-us model's, and the recogniser's
constexpr uint64_t kMaxSendumpBytes = uint64_t{ 256 } << 20;

// A reader over a sendump's bytes, in the byte order its first length gives.
class SendumpReader
{
public:
	SendumpReader(std::string_view bytes, const fs::path &path) : bytes_(bytes), path_(path) {}

	Result<uint32_t> u32()
	{
		if (bytes_.size() - pos_ < 4)
			return corrupt("ends inside its header");
		uint32_t v = 0;
		std::memcpy(&v, bytes_.data() + pos_, 4);
		pos_ += 4;
		if (!orderKnown_) {
			// The first value is a short string's length: a huge one is the
			// other byte order.
			swap_ = v > 65536;
			orderKnown_ = true;
		}
		return swap_ ? __builtin_bswap32(v) : v;
	}
	// A length-prefixed, NUL-terminated header string; empty at the header's end.
	Result<std::string> string()
	{
		Result<uint32_t> n = u32();
		if (!n)
			return n.error();
		if (*n == 0)
			return std::string();
		if (*n > 4096 || bytes_.size() - pos_ < *n)
			return corrupt("has a header string longer than the file");
		std::string s(bytes_.data() + pos_, *n - 1);
		pos_ += *n;
		return s;
	}
	size_t remaining() const { return bytes_.size() - pos_; }
	const uint8_t *here() const
	{
		return reinterpret_cast<const uint8_t *>(bytes_.data() + pos_);
	}
	Error corrupt(const std::string &what) const
	{
		return Error(ErrorCode::Corrupt,
		             path_.string() + ": not a pocketsphinx sendump: it " + what);
	}

private:
	std::string_view bytes_;
	const fs::path &path_;
	size_t pos_ = 0;
	bool orderKnown_ = false;
	bool swap_ = false;
};

// A folder this code wrote: its adaptation.json says so.
bool isAdaptedModel(const fs::path &dir)
{
	Result<std::string> text = readFile(dir / kAdaptationFile, 1 << 24);
	if (!text)
		return false;
	nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
	return j.is_object() && j.value("format", "") == kAdaptationFormat;
}

// "-feat 1s_c_d_dd" lines of a model's feat.params.
Result<std::map<std::string, std::string>> readFeatParams(const fs::path &path)
{
	Result<std::string> text = readFile(path, 1 << 20);
	if (!text)
		return text.error();
	std::map<std::string, std::string> out;
	std::istringstream in(*text);
	std::string key, value;
	while (in >> key >> value)
		out[key] = value;
	return out;
}

// The number of utterances bw's log says it skipped: "s0022 ignored" (no path
// through the phones) and "utt s0022 too short" (under 9 frames). ("Skipped
// utterance" names a transcript, not an id; the short-audio check before bw
// runs keeps those out.)
size_t countIgnored(const fs::path &log, std::span<const std::string> takes)
{
	Result<std::string> text = readFile(log);
	if (!text)
		return 0;
	size_t n = 0;
	for (const std::string &id : takes)
		if (text->find(" " + id + " ignored") != std::string::npos ||
		    text->find("utt " + id + " too short") != std::string::npos)
			++n;
	return n;
}

} // namespace

Result<MixtureWeights> readSendump(const fs::path &path)
{
	Result<std::string> bytes = readFile(path, kMaxSendumpBytes);
	if (!bytes)
		return bytes.error();
	SendumpReader r(*bytes, path);
	Result<std::string> title = r.string();
	if (!title)
		return title.error();
	uint32_t clusters = 0, streams = 1, shift = 10;
	for (int lines = 0;; ++lines) {
		if (lines > 1000)
			return r.corrupt("has a header without an end");
		Result<std::string> line = r.string();
		if (!line)
			return line.error();
		if (line->empty())
			break;
		std::istringstream in(*line);
		std::string key;
		long long value = -1;
		if (!(in >> key >> value))
			continue; // the format's own description
		if (value < 0 || value > 1 << 20)
			return r.corrupt("says " + *line);
		if (key == "cluster_count")
			clusters = static_cast<uint32_t>(value);
		else if (key == "feature_count")
			streams = static_cast<uint32_t>(value);
		else if (key == "mixw_shift")
			shift = static_cast<uint32_t>(value);
	}
	if (clusters != 0)
		return Error(ErrorCode::Unsupported,
		             path.string() + ": a clustered sendump (cluster_count " +
		                     std::to_string(clusters) +
		                     "), which this reader does not expand");
	Result<uint32_t> codewords = r.u32();
	if (!codewords)
		return codewords.error();
	Result<uint32_t> senones = r.u32();
	if (!senones)
		return senones.error();
	if (streams < 1 || streams > 8 || *codewords < 1 || *codewords > 4096 || *senones < 1 ||
	    *senones > (1u << 20) || shift > 16)
		return r.corrupt("claims " + std::to_string(streams) + " streams, " +
		                 std::to_string(*codewords) + " codewords and " +
		                 std::to_string(*senones) + " senones");
	const uint64_t expected = uint64_t{ streams } * *codewords * *senones;
	if (r.remaining() != expected)
		return r.corrupt("holds " + std::to_string(r.remaining()) +
		                 " weight bytes, not the " + std::to_string(expected) +
		                 " its header promises");

	MixtureWeights out;
	out.senones = *senones;
	out.streams = streams;
	out.codewords = *codewords;
	out.weights.resize(expected);
	// Each byte b is the weight's -log base 1.0001, shifted down `shift` bits.
	float table[256];
	for (int b = 0; b < 256; ++b)
		table[b] = static_cast<float>(
		        std::exp(-std::log(1.0001) * static_cast<double>(b << shift)));
	const uint8_t *p = r.here();
	for (uint32_t f = 0; f < streams; ++f)
		for (uint32_t c = 0; c < *codewords; ++c)
			for (uint32_t s = 0; s < *senones; ++s)
				out.weights[(uint64_t{ s } * streams + f) * *codewords + c] =
				        table[*p++];
	return out;
}

Status writeMixtureWeights(const fs::path &path, const MixtureWeights &mixw)
{
	const uint64_t n = uint64_t{ mixw.senones } * mixw.streams * mixw.codewords;
	if (n != mixw.weights.size() || n > 0xffffffffu)
		return Error(ErrorCode::InvalidArgument,
		             path.string() +
		                     ": mixture weights that do not match their dimensions");
	std::string out = "s3\nversion 1.0\n";
	// The binary part starts on a 4-byte boundary, as sphinxtrain's writer has it.
	const size_t lsb = (out.size() + std::strlen("endhdr\n")) & 3;
	out += std::string(lsb ? 4 - lsb : 0, ' ') + "endhdr\n";
	auto put = [&out](uint32_t v) {
		char b[4];
		std::memcpy(b, &v, 4);
		out.append(b, 4);
	};
	put(0x11223344u); // the byte-order mark: the reader swaps if it reads it reversed
	put(mixw.senones);
	put(mixw.streams);
	put(mixw.codewords);
	put(static_cast<uint32_t>(n));
	out.append(reinterpret_cast<const char *>(mixw.weights.data()), n * sizeof(float));
	return writeFileAtomic(path, out);
}

Result<SpeakerAdaptation> adaptAcousticModel(std::span<const AdaptationUtterance> utterances,
                                             const fs::path &outPath, const std::string &source,
                                             const SpeakerAdaptationOptions &options,
                                             const TakeProgress &progress)
{
	const auto t0 = std::chrono::steady_clock::now();
	// "ear/" names the folder ear: its siblings are beside it, not in it.
	fs::path outDir = outPath.lexically_normal();
	if (outDir.filename().empty())
		outDir = outDir.parent_path();
	if (outDir.empty())
		return Error(ErrorCode::InvalidArgument, "no folder to write the adapted model to");
	if (utterances.empty())
		return Error(ErrorCode::InvalidArgument, "no takes to adapt the recogniser to");
	const fs::path bw = options.sphinxtrainDir / "bw";
	const fs::path mapAdapt = options.sphinxtrainDir / "map_adapt";
	for (const auto &[tool, package] :
	     { std::pair{ bw, "sphinxtrain" }, std::pair{ mapAdapt, "sphinxtrain" },
	       std::pair{ options.sphinxFe, "sphinxbase-utils" },
	       std::pair{ options.mdefConvert, "pocketsphinx" } }) {
		std::error_code ec;
		if (!fs::is_regular_file(tool, ec))
			return Error(ErrorCode::NotFound,
			             tool.string() +
			                     ": not found; the adaptation needs "
			                     "Debian's package " +
			                     package + " (scripts/install-deps.sh)");
	}
	const fs::path &base = options.baseModel;
	if (Status s = checkAcousticModel(base); !s)
		return s.error();
	for (const char *file : { "feat.params", "noisedict" })
		if (Status s = checkInputFile(base / file); !s)
			return s.error();
	Result<std::map<std::string, std::string>> feat = readFeatParams(base / "feat.params");
	if (!feat)
		return feat.error();
	// bw's name for how the model ties its Gaussians.
	const std::string modelType = feat->count("-model") ? feat->at("-model") : "cont";
	if (modelType != "ptm" && modelType != "cont" && modelType != "semi")
		return Error(ErrorCode::Unsupported,
		             (base / "feat.params").string() + ": model type " + modelType);
	const std::string ts2cb = "." + modelType + ".";

	std::error_code ec;
	if (fs::exists(fs::symlink_status(outDir, ec)) &&
	    !fs::is_directory(fs::symlink_status(outDir, ec)))
		return Error(ErrorCode::InvalidArgument,
		             outDir.string() + ": exists and is not a folder; not replaced");
	if (fs::exists(outDir, ec) && !fs::is_empty(outDir, ec) && !isAdaptedModel(outDir))
		return Error(ErrorCode::InvalidArgument,
		             outDir.string() +
		                     ": exists and is not an adapted acoustic model (no " +
		                     kAdaptationFile + "); not replaced");

	const fs::path work = temporarySibling(outDir);
	const fs::path model = work / "model";
	// The scratch folder goes, whatever happens.
	const ScopedDirectory scratch(work);
	for (const char *d : { "raw", "mfc", "acc", "model" })
		if (Status s = createDirectories(work / d); !s)
			return s.error();
	// The tools' output, beside the model where a user sees it; kept only
	// when a tool failed (the error names it).
	const fs::path log = outDir.string() + ".sphinxtrain.log";
	fs::remove(log, ec);
	bool keepLog = false;
	struct LogGuard {
		const fs::path &path;
		const bool &keep;
		~LogGuard()
		{
			std::error_code ignored;
			if (!keep)
				fs::remove(path, ignored);
		}
	} logGuard{ log, keepLog };

	// The audio, as the recogniser hears it, and the phones as transcripts.
	SpeakerAdaptation out;
	out.takes = utterances.size();
	std::string fileids, transcription;
	std::vector<std::string> ids;
	for (size_t i = 0; i < utterances.size(); ++i) {
		const AdaptationUtterance &u = utterances[i];
		if (u.id.empty() || u.id.find_first_of("/ \t\n()") != std::string::npos)
			return Error(ErrorCode::InvalidArgument,
			             "\"" + u.id + "\": not an utterance name bw can take");
		Result<AudioClip> clip = readWav(u.audio);
		if (!clip)
			return clip.error();
		Result<std::vector<int16_t>> mono =
		        resampleToMono(clip->samples, clip->sampleRate, clip->channels, kModelRate);
		if (!mono)
			return Error(mono.error().code(),
			             u.audio.string() + ": " + mono.error().message());
		// bw skips an utterance of under 9 frames (90 ms) without naming it.
		if (clip->seconds() < 0.1)
			return Error(ErrorCode::InvalidArgument,
			             u.audio.string() + ": " + std::to_string(clip->seconds()) +
			                     " s of sound is too short to adapt to");
		out.audioSeconds += clip->seconds();
		std::string raw(reinterpret_cast<const char *>(mono->data()),
		                mono->size() * sizeof(int16_t));
		if (Status s = writeFileAtomic(work / "raw" / (u.id + ".raw"), raw); !s)
			return s.error();

		std::string words = "<s>";
		for (const Label &l : u.phones) {
			Result<Phone> p = phoneFromName(l.name);
			if (!p)
				return Error(ErrorCode::Corrupt, u.source + ": \"" + l.name +
				                                         "\" is not a phone of the "
				                                         "project's set");
			// Each phone is a word of the phone dictionary below; a pause is
			// pocketsphinx's silence filler.
			words += " " + (*p == Phone::Sil ? std::string("<sil>") : l.name);
		}
		fileids += u.id + "\n";
		transcription += words + " </s> (" + u.id + ")\n";
		ids.push_back(u.id);
		// One step more than the takes: sphinxtrain's run, the longest.
		if (progress)
			progress(static_cast<int>(i + 1), static_cast<int>(utterances.size() + 1),
			         u.id);
	}
	std::string dict;
	for (Phone p : allPhones()) {
		if (p == Phone::Sil)
			continue;
		std::string upper(phoneName(p));
		for (char &c : upper)
			c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
		dict += std::string(phoneName(p)) + " " + upper + "\n";
	}
	for (const auto &[file, text] : { std::pair{ "adapt.fileids", &fileids },
	                                  std::pair{ "adapt.transcription", &transcription },
	                                  std::pair{ "phones.dict", &dict } })
		if (Status s = writeFileAtomic(work / file, *text); !s)
			return s.error();

	// bw and map_adapt read float mixture weights; Debian ships them quantised.
	fs::path mixw = base / "mixture_weights";
	if (!fs::is_regular_file(mixw, ec)) {
		Result<MixtureWeights> weights = readSendump(base / "sendump");
		if (!weights)
			return weights.error();
		mixw = work / "mixture_weights";
		if (Status s = writeMixtureWeights(mixw, *weights); !s)
			return s.error();
	}
	const std::string mdefText = (work / "mdef.txt").string();
	const std::string endian = std::endian::native == std::endian::little ? "little" : "big";
	auto param = [&feat](const char *key, const char *fallback) {
		auto it = feat->find(key);
		return it != feat->end() ? it->second : std::string(fallback);
	};
	// What bw and map_adapt both read: the model to adapt.
	const std::vector<std::string> modelArgs = {
		"-moddeffn", mdefText,
		"-ts2cbfn",  ts2cb,
		"-meanfn",   (base / "means").string(),
		"-varfn",    (base / "variances").string(),
		"-mixwfn",   mixw.string(),
		"-tmatfn",   (base / "transition_matrices").string()
	};
	auto withModel = [&modelArgs](std::string program, std::vector<std::string> rest) {
		std::vector<std::string> argv{ std::move(program) };
		argv.insert(argv.end(), modelArgs.begin(), modelArgs.end());
		argv.insert(argv.end(), rest.begin(), rest.end());
		return argv;
	};
	const std::vector<std::vector<std::string>> steps = {
		{ options.mdefConvert.string(), "-text", (base / "mdef").string(), mdefText },
		{ options.sphinxFe.string(), "-argfile", (base / "feat.params").string(),
		  "-samprate", std::to_string(kModelRate), "-c", (work / "adapt.fileids").string(),
		  "-di", (work / "raw").string(), "-do", (work / "mfc").string(), "-ei", "raw",
		  "-eo", "mfc", "-raw", "yes", "-input_endian", endian },
		withModel(bw.string(), { "-feat",     param("-feat", "1s_c_d_dd"),
		                         "-svspec",   param("-svspec", "0-12/13-25/26-38"),
		                         "-cmn",      param("-cmn", "batch"),
		                         "-agc",      param("-agc", "none"),
		                         "-varnorm",  param("-varnorm", "no"),
		                         "-dictfn",   (work / "phones.dict").string(),
		                         "-fdictfn",  (base / "noisedict").string(),
		                         "-ctlfn",    (work / "adapt.fileids").string(),
		                         "-lsnfn",    (work / "adapt.transcription").string(),
		                         "-cepdir",   (work / "mfc").string(),
		                         "-cepext",   "mfc",
		                         "-accumdir", (work / "acc").string() }),
		withModel(mapAdapt.string(),
		          { "-accumdir", (work / "acc").string(), "-mapmeanfn",
		            (model / "means").string(), "-mapvarfn", (model / "variances").string(),
		            "-mapmixwfn", (model / "mixture_weights").string(), "-maptmatfn",
		            (model / "transition_matrices").string() }),
	};
	if (progress)
		progress(static_cast<int>(utterances.size()),
		         static_cast<int>(utterances.size() + 1),
		         "sphinxtrain: features, Baum-Welch counts, MAP");
	for (const std::vector<std::string> &step : steps) {
		TH_LOG(SpeakerAdaptation, Debug) << "running " << step.front();
		if (Status s = runProgram(step, log); !s) {
			keepLog = true;
			return s.error();
		}
		if (step.front() == bw.string()) {
			const size_t ignored = countIgnored(log, ids);
			out.takesAligned = ids.size() - ignored;
			if (out.takesAligned == 0) {
				keepLog = true;
				return Error(ErrorCode::InvalidArgument,
				             "bw could align none of the " +
				                     std::to_string(ids.size()) +
				                     " takes to their phones; see " + log.string());
			}
		}
	}
	for (const char *file : { "mdef", "feat.params", "noisedict" })
		if (!fs::copy_file(base / file, model / file, ec))
			return Error(ErrorCode::Io, (model / file).string() + ": " + ec.message());
	nlohmann::json meta = { { "format", kAdaptationFormat },
		                { "version", 1 },
		                { "base_model", fs::absolute(base, ec).string() },
		                { "source", source },
		                { "utterances", ids },
		                { "takes_aligned", out.takesAligned },
		                { "audio_seconds", out.audioSeconds } };
	// A path that is not UTF-8 is written with replacement characters, not thrown on.
	if (Status s = writeFileAtomic(
	            model / kAdaptationFile,
	            meta.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
	    !s)
		return s.error();

	// Into place: the old adapted model (checked above) is moved aside first,
	// so that a failed rename leaves it whole.
	const fs::path old = temporarySibling(outDir);
	const bool hadOld = fs::exists(outDir, ec);
	std::error_code moved;
	if (hadOld)
		fs::rename(outDir, old, moved);
	if (moved)
		return Error(ErrorCode::Io,
		             outDir.string() +
		                     ": cannot move the old model aside: " + moved.message());
	fs::rename(model, outDir, moved);
	if (moved) {
		std::error_code restored;
		if (hadOld)
			fs::rename(old, outDir, restored);
		return Error(ErrorCode::Io,
		             outDir.string() +
		                     ": cannot move the adapted model into "
		                     "place: " +
		                     moved.message() +
		                     (restored ? "; the old model is at " + old.string()
		                               : std::string()));
	}
	if (hadOld && fs::remove_all(old, ec) == static_cast<std::uintmax_t>(-1))
		TH_LOG(SpeakerAdaptation, Warning)
		        << old.string()
		        << ": the replaced model could not be removed: " << ec.message();
	if (progress)
		progress(static_cast<int>(utterances.size() + 1),
		         static_cast<int>(utterances.size() + 1), "adapted");
	out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	return out;
}

Result<SpeakerAdaptation>
adaptAcousticModel(const Corpus &corpus, std::span<const std::string> takes, const fs::path &outDir,
                   const SpeakerAdaptationOptions &options, const TakeProgress &progress)
{
	// Every label file is read (and checked) before any work starts.
	std::vector<AdaptationUtterance> utterances;
	for (const std::string &id : takes) {
		const fs::path dir = corpus.takeDir(id);
		Result<std::vector<Label>> labels = readHtkLabels(dir / options.labelsName);
		if (!labels)
			return labels.error();
		utterances.push_back({ id, dir / corpus_file::kAudio, std::move(*labels),
		                       (dir / options.labelsName).string() });
	}
	std::error_code ec;
	return adaptAcousticModel(utterances, outDir,
	                          "corpus " + fs::absolute(corpus.dir(), ec).string() +
	                                  ", labels " + options.labelsName,
	                          options, progress);
}

Result<std::vector<AdaptationUtterance>> alignRecordings(std::span<const TakeListEntry> recordings,
                                                         const ForcedAlignerOptions &aligner,
                                                         std::vector<std::string> &skipped,
                                                         const TakeProgress &progress)
{
	Result<std::unique_ptr<ForcedAligner>> align = ForcedAligner::create(aligner);
	if (!align)
		return align.error();
	std::vector<AdaptationUtterance> out;
	for (size_t k = 0; k < recordings.size(); ++k) {
		const TakeListEntry &rec = recordings[k];
		Result<AudioClip> audio = readWav(rec.recording);
		if (!audio)
			return audio.error();
		Result<std::vector<Label>> phones = (*align)->align(*audio, rec.transcript);
		if (!phones)
			skipped.push_back(rec.recording.string() + ": " + phones.error().message());
		else {
			char id[32];
			std::snprintf(id, sizeof id, "r%05zu", k + 1);
			out.push_back(
			        { id, rec.recording, std::move(*phones), rec.recording.string() });
		}
		if (progress)
			progress(static_cast<int>(k + 1), static_cast<int>(recordings.size()),
			         rec.recording.filename().string());
	}
	return out;
}

} // namespace th
