#include "capture/source_factory.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include "capture/alsa_audio_source.h"
#include "capture/corpus.h"
#include "capture/file_audio_source.h"
#include "capture/file_frame_source.h"
#include "capture/libcamera_frame_source.h"
#include "capture/paced_audio_source.h"
#include "capture/paced_frame_source.h"
#include "capture/take_audio_source.h"
#include "capture/take_frame_source.h"
#include "capture/v4l2_frame_source.h"

namespace th {

namespace {

struct TakeRef {
	fs::path corpus;
	std::string id;
};

Result<TakeRef> splitTakePath(const std::string &uri, std::string path)
{
	while (path.size() > 1 && path.back() == '/')
		path.pop_back();
	const size_t slash = path.rfind('/');
	if (slash == std::string::npos || slash == 0 || slash + 1 >= path.size())
		return Error{ ErrorCode::InvalidArgument,
			      uri + ": expected take:<corpus dir>/<take id>" };
	TakeRef ref{ path.substr(0, slash), path.substr(slash + 1) };
	if (!isValidTakeId(ref.id))
		return Error{ ErrorCode::InvalidArgument,
			      uri + ": \"" + ref.id + "\" is not a valid take id" };
	return ref;
}

Result<std::unique_ptr<FrameSource>> openFileFrames(const SourceUri &uri, const SourceOptions &)
{
	auto s = FileFrameSource::open(uri.path, uri.text);
	if (!s)
		return s.error();
	return std::unique_ptr<FrameSource>(std::move(*s));
}

// A take's video or audio: Source is TakeFrameSource or TakeAudioSource. A take
// has no parameters, so any query is refused rather than ignored.
template <typename Base, typename Source>
Result<std::unique_ptr<Base>> openTake(const SourceUri &uri)
{
	if (Status s = uri.checkQueryKeys({}); !s)
		return s.error();
	Result<TakeRef> ref = splitTakePath(uri.text, uri.path);
	if (!ref)
		return ref.error();
	Result<Corpus> corpus = Corpus::open(ref->corpus);
	if (!corpus)
		return corpus.error();
	// Said as the user named it, rather than as the take.json that is missing.
	// (Any other fault, such as a folder it may not read, Source::open says.)
	std::error_code ec;
	if (!fs::exists(corpus->takeDir(ref->id), ec) && !ec)
		return Error{ ErrorCode::NotFound, uri.text + ": the corpus " +
			                                   ref->corpus.string() +
			                                   " has no take \"" + ref->id + "\"" };
	auto s = Source::open(*corpus, ref->id, uri.text);
	if (!s)
		return s.error();
	return std::unique_ptr<Base>(std::move(*s));
}

Result<std::unique_ptr<FrameSource>> openTakeFrames(const SourceUri &uri, const SourceOptions &)
{
	return openTake<FrameSource, TakeFrameSource>(uri);
}

Result<std::unique_ptr<FrameSource>> openV4l2Frames(const SourceUri &uri, const SourceOptions &)
{
	return V4l2FrameSource::openUri(uri);
}

Result<std::unique_ptr<AudioSource>> openFileAudio(const SourceUri &uri, const SourceOptions &)
{
	auto s = FileAudioSource::open(uri.path, 0, uri.text);
	if (!s)
		return s.error();
	return std::unique_ptr<AudioSource>(std::move(*s));
}

Result<std::unique_ptr<AudioSource>> openTakeAudio(const SourceUri &uri, const SourceOptions &)
{
	return openTake<AudioSource, TakeAudioSource>(uri);
}

Result<std::unique_ptr<FrameSource>> openLibcameraFrames(const SourceUri &uri,
                                                         const SourceOptions &)
{
	Result<LibcameraConfig> config = libcameraConfigFromUri(uri);
	if (!config)
		return config.error();
	auto s = LibcameraFrameSource::open(*config, uri.text);
	if (!s)
		return s.error();
	return std::unique_ptr<FrameSource>(std::move(*s));
}

Result<std::unique_ptr<AudioSource>> openAlsaAudio(const SourceUri &uri, const SourceOptions &)
{
	Result<AlsaCaptureConfig> config = alsaConfigFromUri(uri);
	if (!config)
		return config.error();
	auto s = AlsaAudioSource::open(*config, uri.text);
	if (!s)
		return s.error();
	return std::unique_ptr<AudioSource>(std::move(*s));
}

// The one table from URI scheme to backend. A backend that a build lacks
// stays listed with a null opener, so that its URIs get a clear message.
struct FrameBackend {
	const char *scheme;
	Result<std::unique_ptr<FrameSource>> (*open)(const SourceUri &, const SourceOptions &);
	// Replayed sources can be paced to real time; devices deliver in it.
	bool replay;
};

struct AudioBackend {
	const char *scheme;
	Result<std::unique_ptr<AudioSource>> (*open)(const SourceUri &, const SourceOptions &);
	bool replay;
};

constexpr FrameBackend kFrameBackends[] = {
	{ "file", openFileFrames, true },
	{ "take", openTakeFrames, true },
	{ "v4l2", openV4l2Frames, false },
	{ "libcamera", openLibcameraFrames, false },
};

constexpr AudioBackend kAudioBackends[] = {
	{ "file", openFileAudio, true },
	{ "take", openTakeAudio, true },
	{ "alsa", openAlsaAudio, false },
};

template <typename Backend, size_t N>
std::string schemeList(const Backend (&table)[N])
{
	std::string out;
	for (const Backend &b : table)
		if (b.open)
			out += (out.empty() ? "" : ", ") + std::string(b.scheme) + ":";
	return out;
}

template <typename Backend, size_t N>
Result<const Backend *> findBackend(const Backend (&table)[N], const SourceUri &uri,
                                    const char *kind)
{
	for (const Backend &b : table) {
		if (uri.scheme != b.scheme)
			continue;
		if (!b.open)
			return Error{ ErrorCode::Unsupported,
				      uri.text + ": this build has no " + uri.scheme + " " + kind +
				              " capture (available: " + schemeList(table) + ")" };
		return &b;
	}
	return Error{ ErrorCode::Unsupported, uri.text + ": unknown " + std::string(kind) +
		                                      " source scheme \"" + uri.scheme +
		                                      ":\" (known: " + schemeList(table) + ")" };
}

// "a=1&b=2" into a map; keys and values are taken literally (no percent
// decoding: device names and numbers need none).
Status parseQuery(const std::string &uri, const std::string &text,
                  std::map<std::string, std::string> &out)
{
	size_t pos = 0;
	while (pos <= text.size()) {
		size_t amp = text.find('&', pos);
		if (amp == std::string::npos)
			amp = text.size();
		const std::string item = text.substr(pos, amp - pos);
		pos = amp + 1;
		if (item.empty())
			continue;
		const size_t eq = item.find('=');
		if (eq == 0 || eq == std::string::npos || eq + 1 == item.size())
			return Error{ ErrorCode::InvalidArgument,
				      uri + ": query parameter \"" + item + "\" is not key=value" };
		const std::string key = item.substr(0, eq);
		if (!out.emplace(key, item.substr(eq + 1)).second)
			return Error{ ErrorCode::InvalidArgument,
				      uri + ": query parameter \"" + key + "\" is given twice" };
	}
	return {};
}

} // namespace

Status SourceUri::checkQueryKeys(const std::vector<std::string> &known) const
{
	for (const auto &[key, value] : query) {
		if (std::find(known.begin(), known.end(), key) != known.end())
			continue;
		std::string list;
		for (const std::string &k : known)
			list += (list.empty() ? "" : ", ") + k;
		return Error{ ErrorCode::InvalidArgument,
			      text + ": unknown parameter \"" + key +
			              "\" (known: " + (list.empty() ? "none" : list) + ")" };
	}
	return {};
}

Result<int64_t> SourceUri::queryInt(const std::string &key, int64_t fallback, int64_t min,
                                    int64_t max) const
{
	auto it = query.find(key);
	if (it == query.end())
		return fallback;
	int64_t v = 0;
	const char *end = it->second.data() + it->second.size();
	auto [ptr, ec] = std::from_chars(it->second.data(), end, v);
	if (ec != std::errc() || ptr != end || v < min || v > max)
		return Error{ ErrorCode::InvalidArgument,
			      text + ": " + key + "=" + it->second + " is not a whole number in " +
			              std::to_string(min) + ".." + std::to_string(max) };
	return v;
}

Result<double> SourceUri::queryNumber(const std::string &key, double fallback, double min,
                                      double max) const
{
	auto it = query.find(key);
	if (it == query.end())
		return fallback;
	double v = 0;
	const char *end = it->second.data() + it->second.size();
	auto [ptr, ec] = std::from_chars(it->second.data(), end, v);
	if (ec != std::errc() || ptr != end || !std::isfinite(v) || v < min || v > max)
		return Error{ ErrorCode::InvalidArgument,
			      text + ": " + key + "=" + it->second + " is not a number in " +
			              std::to_string(min) + ".." + std::to_string(max) };
	return v;
}

std::string SourceUri::queryString(const std::string &key, const std::string &fallback) const
{
	auto it = query.find(key);
	return it == query.end() ? fallback : it->second;
}

std::vector<std::string> frameSourceSchemes()
{
	std::vector<std::string> out;
	for (const FrameBackend &b : kFrameBackends)
		if (b.open)
			out.emplace_back(b.scheme);
	return out;
}

std::vector<std::string> audioSourceSchemes()
{
	std::vector<std::string> out;
	for (const AudioBackend &b : kAudioBackends)
		if (b.open)
			out.emplace_back(b.scheme);
	return out;
}

Result<SourceUri> parseSourceUri(const std::string &uri)
{
	if (uri.empty())
		return Error{ ErrorCode::InvalidArgument, "empty source URI" };
	// An existing path is a path, even when it contains a colon.
	std::error_code ec;
	if (fs::exists(uri, ec))
		return SourceUri{ uri, "file", uri, {} };
	// RFC 3986 scheme: a letter, then letters, digits, "+", "-", "."; at least two
	// characters so that nothing like a drive letter is taken for one.
	size_t colon = uri.find(':');
	bool hasScheme = colon != std::string::npos && colon >= 2 &&
	                 std::isalpha(static_cast<unsigned char>(uri[0]));
	for (size_t i = 1; hasScheme && i < colon; i++) {
		const unsigned char c = static_cast<unsigned char>(uri[i]);
		hasScheme = std::isalnum(c) || c == '+' || c == '-' || c == '.';
	}
	if (!hasScheme)
		return SourceUri{ uri, "file", uri, {} };
	SourceUri out;
	out.text = uri;
	out.scheme = uri.substr(0, colon);
	std::transform(out.scheme.begin(), out.scheme.end(), out.scheme.begin(),
	               [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
	out.path = uri.substr(colon + 1);
	// file:///abs/path and file://localhost/... style: drop the empty authority.
	if (out.scheme == "file" && out.path.rfind("//", 0) == 0) {
		const size_t slash = out.path.find('/', 2);
		const std::string host = out.path.substr(
		        2, slash == std::string::npos ? std::string::npos : slash - 2);
		if (!host.empty() && host != "localhost")
			return Error{ ErrorCode::Unsupported,
				      uri + ": remote file URIs are not supported" };
		out.path = slash == std::string::npos ? "" : out.path.substr(slash);
	}
	if (out.scheme != "file") {
		const size_t q = out.path.find('?');
		if (q != std::string::npos) {
			Status st = parseQuery(uri, out.path.substr(q + 1), out.query);
			if (!st)
				return st.error();
			out.path.resize(q);
		}
	}
	if (out.path.empty())
		return Error{ ErrorCode::InvalidArgument,
			      uri + ": no path after \"" + out.scheme + ":\"" };
	return out;
}

Result<std::unique_ptr<FrameSource>> openFrameSource(const std::string &uri,
                                                     const SourceOptions &options)
{
	Result<SourceUri> parsed = parseSourceUri(uri);
	if (!parsed)
		return parsed.error();
	Result<const FrameBackend *> backend = findBackend(kFrameBackends, *parsed, "video");
	if (!backend)
		return backend.error();
	Result<std::unique_ptr<FrameSource>> source = (*backend)->open(*parsed, options);
	if (!source)
		return source.error();
	if (options.paced && (*backend)->replay)
		return std::unique_ptr<FrameSource>(
		        std::make_unique<PacedFrameSource>(std::move(*source), options.paceClock));
	return source;
}

Result<std::unique_ptr<AudioSource>> openAudioSource(const std::string &uri,
                                                     const SourceOptions &options)
{
	Result<SourceUri> parsed = parseSourceUri(uri);
	if (!parsed)
		return parsed.error();
	Result<const AudioBackend *> backend = findBackend(kAudioBackends, *parsed, "audio");
	if (!backend)
		return backend.error();
	Result<std::unique_ptr<AudioSource>> source = (*backend)->open(*parsed, options);
	if (!source)
		return source.error();
	if (options.paced && (*backend)->replay)
		return std::unique_ptr<AudioSource>(
		        std::make_unique<PacedAudioSource>(std::move(*source), options.paceClock));
	return source;
}

} // namespace th
