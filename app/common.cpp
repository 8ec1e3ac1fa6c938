#include "common.hpp"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

#include "ibvs/config/diagnostics.hpp"
#include "ibvs/io/atomic_file.hpp"

namespace ibvs::app {

void eprint_text(std::string_view text) noexcept {
  const int saved = errno;  // a message between a failure and its strerror must not change it
  std::fwrite(text.data(), 1, text.size(), stderr);
  std::clearerr(stderr);
  errno = saved;
}

StdoutError::StdoutError(int err)
    : std::runtime_error(err ? fmt::format("cannot write to standard output: {}", std::strerror(err))
                             : std::string("cannot write to standard output")),
      err_(err) {}

void oprint_text(std::string_view text) {
  if (text.empty()) return;
  errno = 0;
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size()) throw StdoutError(errno);
}

void report_stdout_error(int err) {
  static bool reported = false;  // one line however many places notice it
  if (reported) return;
  reported = true;
  eprint("ibvs: {}\n", StdoutError(err).what());
}

int check_stdout(int code) {
  errno = 0;
  const bool flush_failed = std::fflush(stdout) != 0;
  const int err = flush_failed ? errno : 0;
  // ferror without a failed flush: an earlier write failed and stdio dropped
  // the text, so its errno is gone.
  if (!flush_failed && !std::ferror(stdout)) return code;
  report_stdout_error(err);
  return code == kOk ? kFailure : code;
}

namespace {

/// stderr's writes: to descriptor 2 as far as it takes them, always reported
/// whole, so that fmt::print(stderr, ...) never throws for a lost message.
ssize_t write_ignoring_failure(void*, const char* buf, size_t n) {
  const int saved = errno;
  size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(STDERR_FILENO, buf + done, n - done);
    if (w > 0) done += static_cast<size_t>(w);
    else if (!(w < 0 && errno == EINTR)) break;
  }
  errno = saved;
  return static_cast<ssize_t>(n);
}

}  // namespace

void protect_standard_streams() {
  for (int fd = 0; fd <= 2; ++fd) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    // Read-only on 1: a write to it still fails (EBADF) and is reported, as on a closed stdout.
    const int null = ::open("/dev/null", fd == 2 ? O_WRONLY : O_RDONLY);
    if (null >= 0 && null != fd) {
      ::dup2(null, fd);
      ::close(null);
    }
  }
  static const cookie_io_functions_t io{nullptr, write_ignoring_failure, nullptr, nullptr};
  if (std::FILE* f = ::fopencookie(nullptr, "w", io)) {
    std::setvbuf(f, nullptr, _IONBF, 0);  // unbuffered, as stderr: each message goes out at once
    stderr = f;                           // glibc's stderr is a variable, meant to be reassigned
  }
}

int guarded(const std::function<int()>& f) {
  int code = kFailure;
  try {
    code = f();
  } catch (const StdoutError& e) {
    report_stdout_error(e.error());
  } catch (const config::ConfigError& e) {
    eprint("{}\n", e.what());
    code = kBadInput;
  } catch (const io::OutputError& e) {
    eprint("ibvs: {}\n", e.what());
    code = kBadInput;
  } catch (const io::WriteError& e) {
    eprint("ibvs: {}\n", e.what());
  } catch (const std::filesystem::filesystem_error& e) {
    eprint("ibvs: error: {}\n", e.what());
  } catch (const std::system_error& e) {
    // fmt::print(stdout, ...) throws this when the stream refuses the text.
    if (std::ferror(stdout)) report_stdout_error(e.code().value());
    else eprint("ibvs: error: {}\n", e.what());
  } catch (const std::exception& e) {
    eprint("ibvs: error: {}\n", e.what());
  }
  return check_stdout(code);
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
