// Result files written all-or-nothing (docs/reliability.md "Outputs").
//
// A run stages every file it produces; nothing appears under its final name until commit().
// Each staged file is a fresh temporary in the target's own directory, created exclusively
// (mkstemp: O_CREAT | O_EXCL, so a name planted there — a file or a symbolic link — is never
// opened or followed), written, flushed and fsync'ed. commit() renames each onto its target
// (rename(2) is atomic and replaces a link at the target, never its referent). An OutputFiles
// destroyed before commit() — a failing run, an exception — removes its temporaries, so a
// failed run leaves neither partial results nor stray files. Concurrent runs writing the
// same target each publish a whole file; the last rename wins.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "tubecert/problem.h"

namespace tubecert::io {

/// An output that cannot be written (ErrorKind::Output): file() is the path, key() the option
/// that chose it, and the message gives the reason. The CLI exits 2, as for bad usage: the
/// location is the user's choice; the JSON error object's kind is "output".
class OutputError : public Error {
 public:
  OutputError(const std::filesystem::path& path, const std::string& option, const std::string& reason);
};

class OutputFiles {
 public:
  OutputFiles() = default;
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;
  ~OutputFiles();

  /// Stages `text` for `path` (its parent directories are created, and removed again if the
  /// run is not committed). `option` names what chose the path (e.g. "--out"), for the error
  /// message. Throws OutputError when the directory cannot be created or the temporary cannot
  /// be written; staging the same path twice replaces the earlier text.
  void stage(const std::filesystem::path& path, const std::string& text, const std::string& option);

  /// Removes `path` at commit, after the renames (a result of an earlier run that this run
  /// does not replace and that would otherwise stand next to its results as if it were one).
  void stage_removal(const std::filesystem::path& path);

  /// Publishes every staged file under its name, then removes the staged removals. Throws
  /// OutputError if a rename fails (the files renamed before it stay published).
  void commit();

  /// Removes the temporaries of every file not yet committed, and the directories stage()
  /// created if they are empty (also done by the destructor).
  void discard() noexcept;

  std::size_t size() const { return staged_.size(); }

 private:
  struct Staged {
    std::filesystem::path target, temporary;
    std::string option;
  };
  std::vector<Staged> staged_;
  std::vector<std::filesystem::path> removals_;
  std::vector<std::filesystem::path> created_dirs_;  // outermost first
};

/// Installs handlers for SIGINT, SIGTERM, SIGHUP and SIGPIPE (standard output piped into a
/// reader that stopped, such as `head`) that remove the temporaries of every
/// OutputFiles of the process (nothing half-written is left, nothing is published), print one
/// line on stderr and end the process with status 128 + the signal (130 for SIGINT, 143 for
/// SIGTERM, 141 for SIGPIPE). OutputFiles::commit blocks these signals while it renames, so a run is published
/// whole or not at all.
void install_signal_cleanup();

/// What the handlers do first, callable directly (async-signal-safe): unlink every staged
/// temporary of the process and remove the directories created for them when empty. For tests.
void unlink_staged_temporaries() noexcept;

}  // namespace tubecert::io
