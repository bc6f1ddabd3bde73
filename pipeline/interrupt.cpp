#include "pipeline/interrupt.h"

#include <csignal>
#include <stdexcept>

#include <signal.h>

namespace chuteflow::pipeline {
namespace {

constexpr int kCaught[] = {SIGINT, SIGTERM, SIGHUP};

// The only state a signal handler may touch; owned by the one live InterruptScope.
volatile std::sig_atomic_t received_signal = 0;
bool scope_alive = false;
struct sigaction previous[std::size(kCaught)];

extern "C" void remember_signal(int signal) {
  if (received_signal == 0) received_signal = signal;
}

}  // namespace

InterruptScope::InterruptScope() {
  if (scope_alive) throw std::logic_error("InterruptScope: one scope at a time");
  scope_alive = true;
  received_signal = 0;
  struct sigaction action {};
  action.sa_handler = remember_signal;
  sigemptyset(&action.sa_mask);
  for (std::size_t i = 0; i < std::size(kCaught); ++i) sigaction(kCaught[i], &action, &previous[i]);
}

InterruptScope::~InterruptScope() {
  for (std::size_t i = 0; i < std::size(kCaught); ++i) sigaction(kCaught[i], &previous[i], nullptr);
  scope_alive = false;
}

int InterruptScope::received() const {
  return received_signal;
}

}  // namespace chuteflow::pipeline
