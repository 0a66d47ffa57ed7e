#include "interrupt.h"

#include <csignal>
#include <string>

namespace app {

namespace {
volatile std::sig_atomic_t g_signal = 0;

extern "C" void onInterrupt(int sig) {
  if (g_signal != 0) std::signal(sig, SIG_DFL);  // the next one ends the process
  g_signal = sig;
}
}  // namespace

Interrupted::Interrupted(int signal)
    : std::runtime_error("interrupted by signal " + std::to_string(signal) +
                         "; temporary outputs removed, earlier outputs kept"),
      m_signal(signal) {}

void installInterruptHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onInterrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking wait returns EINTR and the loop checks the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int pendingInterrupt() {
  return g_signal;
}

void throwIfInterrupted() {
  if (g_signal != 0) throw Interrupted(g_signal);
}

}  // namespace app
