#include "platform/output_set.h"

#include <atomic>
#include <cerrno>
#include <cstring>

#include <sys/stat.h>
#include <unistd.h>

namespace th {

namespace {

fs::path stagingName(const fs::path &target)
{
	static std::atomic<unsigned> counter{ 0 };
	return target.parent_path() /
	       ("." + target.filename().string() + ".stage-" + std::to_string(::getpid()) + "-" +
	        std::to_string(counter.fetch_add(1)));
}

} // namespace

OutputSet::~OutputSet()
{
	if (committed_)
		return;
	std::error_code ec;
	for (const Staged &s : staged_)
		fs::remove_all(s.temporary, ec);
}

Result<fs::path> OutputSet::stageFile(const fs::path &target)
{
	if (Status s = checkOutputFile(target); !s)
		return s.error();
	Staged s{ target, stagingName(target), false };
	staged_.push_back(s);
	return s.temporary;
}

Result<fs::path> OutputSet::stageFolder(const fs::path &target,
                                        const std::function<bool(const std::string &)> &ours)
{
	struct stat st {
	};
	if (::lstat(target.c_str(), &st) == 0) {
		if (!S_ISDIR(st.st_mode))
			return Error{ ErrorCode::InvalidArgument,
				      target.string() + ": exists and is not a folder" };
		std::error_code ec;
		for (fs::directory_iterator it(target, ec), end; !ec && it != end;
		     it.increment(ec)) {
			std::error_code typeEc;
			const std::string name = it->path().filename().string();
			if (!it->is_regular_file(typeEc) || it->is_symlink(typeEc) || !ours(name))
				return Error{
					ErrorCode::InvalidArgument,
					target.string() + ": holds \"" + name +
					        "\", which no earlier run wrote; the folder "
					        "is replaced whole, so give a new or empty one"
				};
		}
		if (ec)
			return Error{ ErrorCode::Io,
				      target.string() + ": cannot list: " + ec.message() };
	}
	Staged s{ target, stagingName(target), true };
	if (Status c = createDirectories(s.temporary); !c)
		return c.error();
	staged_.push_back(s);
	return s.temporary;
}

Status OutputSet::commit()
{
	std::error_code ec;
	for (const Staged &s : staged_) {
		if (!s.folder) {
			if (!fs::exists(s.temporary, ec))
				continue; // staged but never written: the command chose not to
			if (Status r = commitRename(s.temporary, s.target); !r)
				return explain(r.error());
			continue;
		}
		// A folder: the earlier one (checked to hold only our files) aside,
		// the new one in, the earlier one removed.
		const fs::path aside = stagingName(s.target);
		const bool earlier = fs::exists(s.target, ec);
		if (earlier && ::rename(s.target.c_str(), aside.c_str()) != 0)
			return Error{ ErrorCode::Io, s.target.string() + ": cannot move aside: " +
				                             std::strerror(errno) };
		if (::rename(s.temporary.c_str(), s.target.c_str()) != 0) {
			const int e = errno;
			if (earlier)
				::rename(aside.c_str(), s.target.c_str());
			return Error{ ErrorCode::Io,
				      s.target.string() +
				              ": cannot rename into place: " + std::strerror(e) };
		}
		if (earlier)
			fs::remove_all(aside, ec);
	}
	committed_ = true;
	return {};
}

Error OutputSet::explain(const Error &error) const
{
	std::string m = error.message();
	for (const Staged &s : staged_) {
		const std::string from = s.temporary.string(), to = s.target.string();
		for (size_t at = m.find(from); at != std::string::npos;
		     at = m.find(from, at + to.size()))
			m.replace(at, from.size(), to);
	}
	return { error.code(), m };
}

} // namespace th
