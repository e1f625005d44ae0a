#include "capture/source_factory.h"

#include <algorithm>
#include <cctype>

#include "capture/corpus.h"
#include "capture/file_audio_source.h"
#include "capture/file_frame_source.h"
#include "capture/paced_audio_source.h"
#include "capture/paced_frame_source.h"
#include "capture/take_audio_source.h"
#include "capture/take_frame_source.h"

namespace th {

namespace {

// Schemes of the hardware backends that a later issue adds behind the same
// FrameSource/AudioSource interfaces.
bool isHardwareScheme(const std::string &scheme)
{
	return scheme == "v4l2" || scheme == "libcamera" || scheme == "alsa";
}

Error unsupportedScheme(const std::string &uri, const std::string &scheme, const char *kind)
{
	if (isHardwareScheme(scheme))
		return {
			ErrorCode::Unsupported,
			uri + ": " + scheme + " " + kind +
			        " capture is not available in this build yet (use file: or take:)"
		};
	return { ErrorCode::Unsupported, uri + ": unknown " + std::string(kind) +
		                                 " source scheme \"" + scheme +
		                                 ":\" (known: file:, take:)" };
}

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

} // namespace

Result<SourceUri> parseSourceUri(const std::string &uri)
{
	if (uri.empty())
		return Error{ ErrorCode::InvalidArgument, "empty source URI" };
	// An existing path is a path, even when it contains a colon.
	std::error_code ec;
	if (fs::exists(uri, ec))
		return SourceUri{ "file", uri };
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
		return SourceUri{ "file", uri };
	SourceUri out;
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
	std::unique_ptr<FrameSource> source;
	if (parsed->scheme == "file") {
		auto s = FileFrameSource::open(parsed->path, uri);
		if (!s)
			return s.error();
		source = std::move(*s);
	} else if (parsed->scheme == "take") {
		Result<TakeRef> ref = splitTakePath(uri, parsed->path);
		if (!ref)
			return ref.error();
		Result<Corpus> corpus = Corpus::open(ref->corpus);
		if (!corpus)
			return corpus.error();
		auto s = TakeFrameSource::open(*corpus, ref->id, uri);
		if (!s)
			return s.error();
		source = std::move(*s);
	} else {
		return unsupportedScheme(uri, parsed->scheme, "video");
	}
	if (options.paced)
		source = std::make_unique<PacedFrameSource>(std::move(source), options.paceClock);
	return source;
}

Result<std::unique_ptr<AudioSource>> openAudioSource(const std::string &uri,
                                                     const SourceOptions &options)
{
	Result<SourceUri> parsed = parseSourceUri(uri);
	if (!parsed)
		return parsed.error();
	std::unique_ptr<AudioSource> source;
	if (parsed->scheme == "file") {
		auto s = FileAudioSource::open(parsed->path, 0, uri);
		if (!s)
			return s.error();
		source = std::move(*s);
	} else if (parsed->scheme == "take") {
		Result<TakeRef> ref = splitTakePath(uri, parsed->path);
		if (!ref)
			return ref.error();
		Result<Corpus> corpus = Corpus::open(ref->corpus);
		if (!corpus)
			return corpus.error();
		auto s = TakeAudioSource::open(*corpus, ref->id, uri);
		if (!s)
			return s.error();
		source = std::move(*s);
	} else {
		return unsupportedScheme(uri, parsed->scheme, "audio");
	}
	if (options.paced)
		source = std::make_unique<PacedAudioSource>(std::move(source), options.paceClock);
	return source;
}

} // namespace th
