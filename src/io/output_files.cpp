#include "tubecert/io/output_files.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <system_error>
#include <vector>

namespace tubecert::io {

OutputError::OutputError(const std::filesystem::path& path, const std::string& option, const std::string& reason)
    : Error(ErrorKind::Output, input_error_message(path.string(), option, "a writable output location", reason),
            path.string(), option) {}

namespace {

// The staged temporaries of the process, in a form a signal handler may read: fixed slots,
// each published (state 2) only after its path is fully written.
constexpr int kSlots = 256;
struct Slot {
  std::atomic<int> state{0};  // 0 free, 1 being written, 2 holds a path
  bool directory = false;     // a directory created for the temporaries (removed when empty)
  char path[4096];
};
Slot g_slots[kSlots];

void register_temporary(const std::string& p, bool directory = false) {
  if (p.size() >= sizeof(Slot::path)) return;  // cannot be cleaned by a handler (still by discard)
  for (Slot& s : g_slots) {
    int expected = 0;
    if (s.state.compare_exchange_strong(expected, 1)) {
      std::memcpy(s.path, p.c_str(), p.size() + 1);
      s.directory = directory;
      s.state.store(2);
      return;
    }
  }
}

void unregister_temporary(const std::string& p) {
  for (Slot& s : g_slots)
    if (s.state.load() == 2 && std::strcmp(s.path, p.c_str()) == 0) {
      s.state.store(0);
      return;
    }
}

void on_signal(int sig) {
  unlink_staged_temporaries();
  const char* msg = sig == SIGINT    ? "tubecert: interrupted (SIGINT): nothing was written\n"
                    : sig == SIGTERM ? "tubecert: terminated (SIGTERM): nothing was written\n"
                    : sig == SIGPIPE ? "tubecert: standard output was closed (SIGPIPE): nothing was written\n"
                                     : "tubecert: hung up (SIGHUP): nothing was written\n";
  const ssize_t ignored = ::write(STDERR_FILENO, msg, std::strlen(msg));
  (void)ignored;
  ::_exit(128 + sig);
}

// Blocks the cleanup signals for the life of the object (the renames of commit()).
class BlockSignals {
 public:
  BlockSignals() {
    sigemptyset(&set_);
    for (int s : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) sigaddset(&set_, s);
    pthread_sigmask(SIG_BLOCK, &set_, &old_);
  }
  ~BlockSignals() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }

 private:
  sigset_t set_, old_;
};

// The process's file-creation mask (umask has no read-only form: set and restore).
mode_t current_umask() {
  const mode_t m = ::umask(022);
  ::umask(m);
  return m;
}
}  // namespace

void unlink_staged_temporaries() noexcept {
  for (Slot& s : g_slots)
    if (s.state.load() == 2 && !s.directory) ::unlink(s.path);
  // The created directories, innermost first whatever their slots' order: rmdir fails on a
  // directory that still holds anything, so a few passes empty a nested chain.
  for (int pass = 0; pass < 16; ++pass)
    for (Slot& s : g_slots)
      if (s.state.load() == 2 && s.directory) ::rmdir(s.path);
}

void install_signal_cleanup() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) ::sigaction(s, &sa, nullptr);
}

OutputFiles::~OutputFiles() { discard(); }

void OutputFiles::discard() noexcept {
  for (const Staged& s : staged_) {
    ::unlink(s.temporary.c_str());
    unregister_temporary(s.temporary.string());
  }
  staged_.clear();
  removals_.clear();
  for (auto it = created_dirs_.rbegin(); it != created_dirs_.rend(); ++it) {
    ::rmdir(it->c_str());  // only when empty: a file published by this run keeps it
    unregister_temporary(it->string());
  }
  created_dirs_.clear();
}

void OutputFiles::stage_removal(const std::filesystem::path& path) { removals_.push_back(path); }

namespace {
// The part of `p` that exists is left to the system to resolve (a ".." there follows the links
// the system follows); the part below it that does not exist yet is normalised lexically, so
// that `--out o/x/../y` creates o and o/y, not an o/x that nothing ever uses.
std::filesystem::path normalise_missing_tail(const std::filesystem::path& p) {
  std::filesystem::path prefix, tail;
  bool missing = false;
  std::error_code ec;
  for (const std::filesystem::path& part : p) {
    if (!missing && std::filesystem::exists(prefix / part, ec)) {
      prefix /= part;
      continue;
    }
    missing = true;
    tail /= part;
  }
  if (tail.empty()) return p;
  tail = tail.lexically_normal();
  return tail == "." ? prefix : prefix / tail;
}
}  // namespace

void OutputFiles::stage(const std::filesystem::path& given, const std::string& text, const std::string& option) {
  const std::filesystem::path path = normalise_missing_tail(given);
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  std::vector<std::filesystem::path> missing;  // innermost first
  for (std::filesystem::path d = dir; !d.empty() && !std::filesystem::exists(d, ec); d = d.parent_path()) {
    missing.push_back(d);
    if (d == d.parent_path()) break;
  }
  std::filesystem::create_directories(dir, ec);
  for (auto it = missing.rbegin(); it != missing.rend(); ++it)
    if (std::error_code e; std::filesystem::is_directory(*it, e)) {
      created_dirs_.push_back(*it);
      register_temporary(it->string(), true);
    }
  if (ec) throw OutputError(path, option, "cannot create the directory " + dir.string() + ": " + ec.message());
  if (std::filesystem::is_directory(path, ec))
    throw OutputError(path, option, "a directory stands at that name");
  std::string pattern = (dir / ("." + path.filename().string() + ".tmp.XXXXXX")).string();
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) throw OutputError(path, option, std::string("cannot create a temporary file: ") + std::strerror(errno));
  const std::filesystem::path temporary = pattern;
  register_temporary(pattern);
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
    unregister_temporary(pattern);
    throw OutputError(path, option, std::string("cannot write: ") + std::strerror(err));
  }
  for (Staged& s : staged_)
    if (s.target == path) {
      ::unlink(s.temporary.c_str());
      unregister_temporary(s.temporary.string());
      s.temporary = temporary;
      return;
    }
  staged_.push_back({path, temporary, option});
}

void OutputFiles::commit() {
  const BlockSignals block;  // published whole or not at all
  while (!staged_.empty()) {
    const Staged s = staged_.front();
    if (std::rename(s.temporary.c_str(), s.target.c_str()) != 0) {
      const int err = errno;
      discard();
      throw OutputError(s.target, s.option, std::string("cannot rename the finished file into place: ") +
                                                std::strerror(err));
    }
    unregister_temporary(s.temporary.string());
    staged_.erase(staged_.begin());
  }
  for (const std::filesystem::path& p : removals_) ::unlink(p.c_str());
  removals_.clear();
  for (const std::filesystem::path& d : created_dirs_) unregister_temporary(d.string());
  created_dirs_.clear();
}

}  // namespace tubecert::io
