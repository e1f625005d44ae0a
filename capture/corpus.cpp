#include "capture/corpus.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "capture/corpus_layout.h"
#include "platform/json_limits.h"
#include "platform/log.h"

namespace th {

TH_LOG_DEFINE_CATEGORY(Corpus)

namespace {

constexpr uint64_t kMaxJsonBytes = uint64_t{ 64 } << 20;
constexpr const char *kTakeFormatName = "talkinghead-take";
constexpr int kTakeVersion = 1;

// Reads typed, range-checked fields of one JSON object, keeping the first fault
// (named by file and key) so the caller can check once at the end.
class FieldReader
{
public:
	FieldReader(const nlohmann::json &object, const fs::path &file)
	        : object_(object), file_(file)
	{}

	const nlohmann::json *find(const char *key, bool required)
	{
		if (error_)
			return nullptr;
		auto it = object_.find(key);
		if (it == object_.end()) {
			if (required)
				fail(key, "is missing");
			return nullptr;
		}
		return &*it;
	}

	void string(const char *key, std::string &out, bool required = true)
	{
		const nlohmann::json *v = find(key, required);
		if (!v)
			return;
		if (!v->is_string())
			return fail(key, "must be a string");
		out = v->get<std::string>();
	}

	void integer(const char *key, int64_t &out, int64_t min, int64_t max, bool required = true)
	{
		const nlohmann::json *v = find(key, required);
		if (!v)
			return;
		if (!v->is_number_integer())
			return fail(key, "must be an integer");
		if (v->is_number_unsigned() &&
		    v->get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()))
			return fail(key, "is out of range");
		const int64_t x = v->get<int64_t>();
		if (x < min || x > max)
			return fail(key, "must be in [" + std::to_string(min) + ", " +
			                         std::to_string(max) + "], got " +
			                         std::to_string(x));
		out = x;
	}

	void integer(const char *key, int &out, int min, int max, bool required = true)
	{
		int64_t x = out;
		integer(key, x, min, max, required);
		out = static_cast<int>(x);
	}

	void number(const char *key, double &out, double min, double max, bool required = true)
	{
		const nlohmann::json *v = find(key, required);
		if (!v)
			return;
		if (!v->is_number())
			return fail(key, "must be a number");
		const double x = v->get<double>();
		if (!std::isfinite(x) || x < min || x > max)
			return fail(key, "must be in [" + std::to_string(min) + ", " +
			                         std::to_string(max) + "], got " +
			                         std::to_string(x));
		out = x;
	}

	void boolean(const char *key, bool &out, bool required = true)
	{
		const nlohmann::json *v = find(key, required);
		if (!v)
			return;
		if (!v->is_boolean())
			return fail(key, "must be true or false");
		out = v->get<bool>();
	}

	void fail(const char *key, const std::string &what)
	{
		if (!error_)
			error_ = Error{ ErrorCode::Corrupt,
				        file_.string() + ": \"" + key + "\" " + what };
	}

	const std::optional<Error> &error() const { return error_; }

private:
	const nlohmann::json &object_;
	const fs::path &file_;
	std::optional<Error> error_;
};

Result<nlohmann::json> readJsonObject(const fs::path &file)
{
	Result<std::string> text = readFile(file, kMaxJsonBytes);
	if (!text)
		return text.error();
	if (Status s = checkJsonDepth(*text, file.string()); !s)
		return s.error();
	nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
	if (j.is_discarded())
		return Error{ ErrorCode::Corrupt, file.string() + ": not valid JSON" };
	if (!j.is_object())
		return Error{ ErrorCode::Corrupt, file.string() + ": not a JSON object" };
	return j;
}

// dump() throws on invalid UTF-8 by default; a transcript typed on a strange
// terminal must not bring the writer down.
std::string dumpJson(const nlohmann::ordered_json &j)
{
	return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

Status validateCorpusInfo(const CorpusInfo &info, const std::string &where)
{
	auto bad = [&](const std::string &what) {
		return Status(Error{ ErrorCode::InvalidArgument, where + ": " + what });
	};
	if (info.format != kCorpusFormatName)
		return bad("format must be \"" + std::string(kCorpusFormatName) + "\"");
	if (info.version != kCorpusVersion)
		return bad("version must be " + std::to_string(kCorpusVersion));
	if (info.width < 1 || info.width > 65535 || info.height < 1 || info.height > 65535)
		return bad("frame size out of range");
	if (!std::isfinite(info.fps) || info.fps <= 0 || info.fps > 1000)
		return bad("fps out of range");
	if (info.audioRate < 0 || info.audioRate > 1'000'000)
		return bad("audio rate out of range");
	if (info.audioChannels < 1 || info.audioChannels > 64)
		return bad("audio channels out of range");
	return {};
}

std::string corpusJson(const CorpusInfo &info)
{
	nlohmann::ordered_json j;
	j["format"] = info.format;
	j["version"] = info.version;
	j["width"] = info.width;
	j["height"] = info.height;
	j["fps"] = info.fps;
	j["audio_rate"] = info.audioRate;
	j["audio_channels"] = info.audioChannels;
	j["speaker"] = info.speaker;
	j["takes"] = info.takes;
	return dumpJson(j);
}

} // namespace

int64_t htkEndOf(int64_t count, double rate)
{
	const auto whole = static_cast<int64_t>(rate);
	if (static_cast<double>(whole) == rate && whole > 0) // exact for integer rates
		return (count * kHtkUnitsPerSecond + whole - 1) / whole;
	// Fractional rates (29.97 fps): a tolerance keeps an exact product from
	// being rounded up by floating-point noise.
	return static_cast<int64_t>(
	        std::ceil(static_cast<double>(count) * kHtkUnitsPerSecond / rate - 1e-6));
}

bool isValidTakeId(const std::string &id)
{
	if (id.empty() || id.size() > 64 || id.front() == '.')
		return false;
	return std::all_of(id.begin(), id.end(), [](char c) {
		return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
		       c == '_' || c == '-' || c == '.';
	});
}

Result<TakeInfo> readTakeJson(const fs::path &file)
{
	Result<nlohmann::json> j = readJsonObject(file);
	if (!j)
		return j.error();
	FieldReader r(*j, file);
	std::string format;
	int64_t version = 0;
	r.string("format", format);
	r.integer("version", version, 1, std::numeric_limits<int64_t>::max());
	if (!r.error() && format != kTakeFormatName)
		r.fail("format", "must be \"" + std::string(kTakeFormatName) + "\"");
	if (!r.error() && version > kTakeVersion)
		return Error{ ErrorCode::Unsupported,
			      file.string() + ": take format version " + std::to_string(version) +
			              " is newer than this program reads (" +
			              std::to_string(kTakeVersion) + ")" };
	TakeInfo info;
	r.string("id", info.id);
	r.string("transcript", info.transcript);
	r.integer("frame_count", info.frameCount, 0, int64_t{ 1 } << 40);
	r.number("duration", info.duration, 0, 1e9);
	r.string("source", info.source);
	r.boolean("complete", info.complete);
	r.integer("audio_start_ns", info.audioStartNs, std::numeric_limits<int64_t>::min(),
	          std::numeric_limits<int64_t>::max());
	r.string("video_codec", info.videoCodec);
	if (!r.error() && !isValidTakeId(info.id))
		r.fail("id", "is not a valid take id");
	if (!r.error() && (info.videoCodec.empty() || info.videoCodec.size() > 16))
		r.fail("video_codec", "must be a short codec name such as \"MJPG\"");
	if (r.error())
		return *r.error();
	return info;
}

Status writeTakeJson(const fs::path &file, const TakeInfo &info)
{
	if (!isValidTakeId(info.id))
		return Error{ ErrorCode::InvalidArgument,
			      file.string() + ": invalid take id \"" + info.id + "\"" };
	nlohmann::ordered_json j;
	j["format"] = kTakeFormatName;
	j["version"] = kTakeVersion;
	j["id"] = info.id;
	j["transcript"] = info.transcript;
	j["frame_count"] = info.frameCount;
	j["duration"] = info.duration;
	j["source"] = info.source;
	j["complete"] = info.complete;
	j["audio_start_ns"] = info.audioStartNs;
	j["video_codec"] = info.videoCodec;
	return writeFileAtomic(file, dumpJson(j));
}

Result<Corpus> Corpus::create(const fs::path &dir, const CorpusInfo &info)
{
	if (Status s = validateCorpusInfo(info, dir.string()); !s)
		return s.error();
	if (!info.takes.empty())
		return Error{ ErrorCode::InvalidArgument,
			      dir.string() + ": a new corpus starts with no takes" };
	std::error_code ec;
	if (fs::exists(dir, ec)) {
		if (!fs::is_directory(dir, ec))
			return Error{ ErrorCode::InvalidArgument,
				      dir.string() + ": exists and is not a folder" };
		if (!fs::is_empty(dir, ec))
			return Error{
				ErrorCode::InvalidArgument,
				dir.string() + ": folder is not empty (" +
				        (fs::exists(dir / corpus_file::kCorpusJson, ec)
				                 ? "a corpus is already there"
				                 : "refusing to mix a corpus with other files") +
				        ")"
			};
	}
	if (Status s = createDirectories(dir / corpus_file::kTakesDir); !s)
		return s.error();
	if (Status s = writeFileAtomic(dir / corpus_file::kCorpusJson, corpusJson(info)); !s)
		return s.error();
	TH_LOG(Corpus, Info) << "created corpus " << dir.string();
	return Corpus(dir, info);
}

Result<Corpus> Corpus::open(const fs::path &dir)
{
	const fs::path file = dir / corpus_file::kCorpusJson;
	Result<nlohmann::json> j = readJsonObject(file);
	if (!j)
		return j.error();
	FieldReader r(*j, file);
	CorpusInfo info;
	r.string("format", info.format);
	if (!r.error() && info.format != kCorpusFormatName)
		return Error{ ErrorCode::Corrupt, file.string() + ": format is \"" + info.format +
			                                  "\", not \"" + kCorpusFormatName + "\"" };
	int64_t version = 0;
	r.integer("version", version, 1, std::numeric_limits<int64_t>::max());
	if (!r.error() && version > kCorpusVersion)
		return Error{ ErrorCode::Unsupported,
			      file.string() + ": corpus format version " + std::to_string(version) +
			              " is newer than this program reads (" +
			              std::to_string(kCorpusVersion) + ")" };
	info.version = static_cast<int>(version);
	r.integer("width", info.width, 1, 65535);
	r.integer("height", info.height, 1, 65535);
	r.number("fps", info.fps, 1e-3, 1000);
	r.integer("audio_rate", info.audioRate, 0, 1'000'000);
	r.integer("audio_channels", info.audioChannels, 1, 64);
	r.string("speaker", info.speaker, /*required=*/false);
	if (const nlohmann::json *takes = r.find("takes", true)) {
		if (!takes->is_array())
			r.fail("takes", "must be an array of take ids");
		// A set for the duplicate test: a list of 200,000 takes took minutes
		// with a linear search each.
		std::unordered_set<std::string> seen;
		seen.reserve(takes->size());
		for (size_t i = 0; !r.error() && i < takes->size(); i++) {
			const nlohmann::json &t = (*takes)[i];
			if (!t.is_string() || !isValidTakeId(t.get<std::string>())) {
				r.fail("takes",
				       "entry " + std::to_string(i) + " is not a valid take id");
				break;
			}
			std::string id = t.get<std::string>();
			if (!seen.insert(id).second) {
				r.fail("takes", "lists \"" + id + "\" twice");
				break;
			}
			info.takes.push_back(std::move(id));
		}
	}
	if (r.error())
		return *r.error();
	return Corpus(dir, std::move(info));
}

Result<TakeInfo> Corpus::readTake(const std::string &id) const
{
	if (!isValidTakeId(id))
		return Error{ ErrorCode::InvalidArgument,
			      dir_.string() + ": invalid take id \"" + id + "\"" };
	const fs::path file = takeDir(id) / corpus_file::kTakeJson;
	Result<TakeInfo> take = readTakeJson(file);
	if (!take)
		return take;
	if (take->id != id)
		return Error{ ErrorCode::Corrupt, file.string() + ": \"id\" is \"" + take->id +
			                                  "\" but the folder is \"" + id + "\"" };
	return take;
}

Status Corpus::registerTake(const std::string &id)
{
	if (!isValidTakeId(id))
		return Error{ ErrorCode::InvalidArgument,
			      dir_.string() + ": invalid take id \"" + id + "\"" };
	if (std::find(info_.takes.begin(), info_.takes.end(), id) != info_.takes.end())
		return {};
	std::error_code ec;
	if (!fs::is_regular_file(takeDir(id) / corpus_file::kTakeJson, ec))
		return Error{ ErrorCode::NotFound,
			      takeDir(id).string() + ": no take to register (no take.json)" };
	CorpusInfo updated = info_;
	updated.takes.push_back(id);
	if (Status s = writeFileAtomic(dir_ / corpus_file::kCorpusJson, corpusJson(updated)); !s)
		return s;
	// Only the list changes: writers on other threads may be reading the format fields.
	info_.takes.push_back(id);
	return {};
}

} // namespace th
