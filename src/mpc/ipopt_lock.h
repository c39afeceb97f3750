// One process-wide lock around every Ipopt solve. The Debian Ipopt (3.11) calls MUMPS, which
// is not thread-safe, and takes no lock of its own (Ipopt does from 3.14 on); sweeps run
// controllers in several threads and may fall back to Ipopt in any of them.
#pragma once

#include <mutex>

namespace tubecert::mpc {

inline std::mutex& ipopt_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace tubecert::mpc
