// The out-of-memory path of the program under --memory-limit (docs/reliability.md "Limits").
#pragma once

#include <cstddef>

namespace tubecert::cli {

/// Prepares the process for an address-space limit of `bytes` and sets it (RLIMIT_AS).
/// Returns false (errno set) if the limit cannot be set. After it:
/// - operator new throws std::bad_alloc past the limit, after giving back a reserve of address
///   space so that the unwinding that follows can allocate;
/// - GMP allocates through functions of ours: GMP cannot recover from a failed allocation (its
///   documentation leaves a throw through its C frames undefined), so a failure there ends the
///   run at once, like any other out-of-memory end: the staged temporaries are removed, the
///   message (and with --json the error object) is printed, and the status is 3;
/// - an abort after a failed allocation (std::terminate from a destructor that allocates while
///   unwinding, glibc's fatal errors) ends the same way instead of with SIGABRT;
/// - the unwinder's library (libgcc_s, which glibc loads on first use) is loaded before the
///   limit exists, so that a throw near the limit can always unwind.
/// `json` says whether the error object goes to standard output too.
bool install_memory_limit(double bytes, bool json);

/// What the out-of-memory end prints (for the ordinary bad_alloc path of main, so that both
/// ends say the same).
const char* out_of_memory_message();

}  // namespace tubecert::cli
