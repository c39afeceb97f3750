#include "tubecert/io/output_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <system_error>

namespace tubecert::io {

OutputError::OutputError(const std::filesystem::path& path, const std::string& option, const std::string& reason)
    : InputError(path.string(), option, "a writable output location", reason) {}

namespace {
// The process's file-creation mask (umask has no read-only form: set and restore).
mode_t current_umask() {
  const mode_t m = ::umask(022);
  ::umask(m);
  return m;
}
}  // namespace

OutputFiles::~OutputFiles() { discard(); }

void OutputFiles::discard() noexcept {
  for (const Staged& s : staged_) ::unlink(s.temporary.c_str());
  staged_.clear();
}

void OutputFiles::stage(const std::filesystem::path& path, const std::string& text, const std::string& option) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw OutputError(path, option, "cannot create the directory " + dir.string() + ": " + ec.message());
  if (std::filesystem::is_directory(path, ec))
    throw OutputError(path, option, "a directory stands at that name");
  std::string pattern = (dir / ("." + path.filename().string() + ".tmp.XXXXXX")).string();
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) throw OutputError(path, option, std::string("cannot create a temporary file: ") + std::strerror(errno));
  const std::filesystem::path temporary = pattern;
  std::size_t done = 0;
  int err = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd, text.data() + done, text.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    done += static_cast<std::size_t>(w);
  }
  if (err == 0 && ::fchmod(fd, 0666 & ~current_umask()) != 0) err = errno;  // mkstemp creates 0600
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(temporary.c_str());
    throw OutputError(path, option, std::string("cannot write: ") + std::strerror(err));
  }
  for (Staged& s : staged_)
    if (s.target == path) {
      ::unlink(s.temporary.c_str());
      s.temporary = temporary;
      return;
    }
  staged_.push_back({path, temporary, option});
}

void OutputFiles::commit() {
  while (!staged_.empty()) {
    const Staged s = staged_.front();
    if (std::rename(s.temporary.c_str(), s.target.c_str()) != 0) {
      const int err = errno;
      discard();
      throw OutputError(s.target, s.option, std::string("cannot rename the finished file into place: ") +
                                                std::strerror(err));
    }
    staged_.erase(staged_.begin());
  }
}

}  // namespace tubecert::io
