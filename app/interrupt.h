#pragma once
// SIGINT / SIGTERM as an orderly stop: the handler only records the signal; long loops call
// throwIfInterrupted() between steps, and the exception unwinds through the RAII owners of
// temporaries and child processes (StagedFolder, Mp4Encoder), which clean up. main() maps
// Interrupted to exit status 128 + signal, as a shell does.
#include <stdexcept>

namespace app {

class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal);
  int signal() const { return m_signal; }

 private:
  int m_signal;
};

// Installs the handlers (idempotent). A second signal of the same kind while stopping restores
// the default action, so a stuck cleanup can still be killed with a second Ctrl-C.
void installInterruptHandlers();
// The signal received so far, or 0.
int pendingInterrupt();
void throwIfInterrupted();

}  // namespace app
