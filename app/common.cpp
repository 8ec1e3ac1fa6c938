#include "common.hpp"

#include <csignal>

#include <fmt/format.h>

#include "ibvs/config/diagnostics.hpp"
#include "ibvs/io/atomic_file.hpp"

namespace ibvs::app {

int guarded(const std::function<int()>& f) {
  try {
    return f();
  } catch (const config::ConfigError& e) {
    fmt::print(stderr, "{}\n", e.what());
    return kBadInput;
  } catch (const io::OutputError& e) {
    fmt::print(stderr, "ibvs: {}\n", e.what());
    return kBadInput;
  } catch (const io::WriteError& e) {
    fmt::print(stderr, "ibvs: {}\n", e.what());
    return kFailure;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ibvs: error: {}\n", e.what());
    return kFailure;
  }
}

std::atomic<bool>& stop_requested() {
  static std::atomic<bool> flag{false};
  return flag;
}

std::atomic<bool>& hard_stop() {
  static std::atomic<bool> flag{false};
  return flag;
}

namespace {
extern "C" void on_signal(int) {
  if (stop_requested().load()) hard_stop().store(true);
  stop_requested().store(true);
}
}  // namespace

void install_signal_handlers() {
  (void)stop_requested();
  (void)hard_stop();
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);  // the terminal closed: commit the rows as for SIGTERM
  std::signal(SIGQUIT, on_signal);
}

std::filesystem::path default_out_dir(const std::string& config_path, const std::string& out) {
  if (!out.empty()) return out;
  return std::filesystem::path("results") / std::filesystem::path(config_path).stem();
}

}  // namespace ibvs::app
