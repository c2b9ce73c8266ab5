// SPDX-License-Identifier: MIT
// fabmarkd as a child process, as systemd runs it: started with a config and any
// environment the unit would give it (NOTIFY_SOCKET, WATCHDOG_USEC), its stderr
// kept in a file (where it prints the control page's address, its token once,
// and the journal's lines), signalled and waited for with a bound, so that a
// daemon that hangs fails its test instead of hanging CI.
#pragma once

#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace fabmark::testing {

struct DaemonOptions {
  // The daemon kept to the first CPU, so that another program the test runs (a
  // browser) is not starved by the loop's real-time threads.
  bool one_cpu = false;
  std::vector<std::pair<std::string, std::string>> environment;  // set in the child only
};

class DaemonProcess {
 public:
  DaemonProcess(const std::string& config, const std::string& log, DaemonOptions options = {}) : log_(log) {
    pid_ = ::fork();
    if (pid_ == 0) {
      if (options.one_cpu && ::sysconf(_SC_NPROCESSORS_ONLN) > 1) {
        cpu_set_t first;
        CPU_ZERO(&first);
        CPU_SET(0, &first);
        ::sched_setaffinity(0, sizeof first, &first);  // inherited by its threads
      }
      for (const auto& [name, value] : options.environment) ::setenv(name.c_str(), value.c_str(), 1);
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (fd < 0 || ::dup2(fd, 2) < 0) ::_exit(127);
      ::execl(FABMARKD_BIN, FABMARKD_BIN, "--config", config.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~DaemonProcess() {
    if (pid_ > 0 && !stopped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  [[nodiscard]] bool started() const { return pid_ > 0; }
  [[nodiscard]] std::string log() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  // The port of "control page on http://ADDRESS:PORT/", once printed; 0 if the
  // daemon ended or `seconds` passed first.
  int wait_for_port(int seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    while (std::chrono::steady_clock::now() < until) {
      const std::string text = log();
      const auto at = text.find("control page on http://");
      if (at != std::string::npos) {
        const auto colon = text.find(':', at + 23);
        if (colon != std::string::npos) return std::atoi(text.c_str() + colon + 1);
      }
      if (reaped()) return 0;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return 0;
  }

  // Sends `signal` (false if the daemon already ended or was never started).
  bool signal(int sig) { return !stopped_ && pid_ > 0 && ::kill(pid_, sig) == 0; }

  // Its exit code once it has ended, waiting at most `seconds` (then SIGKILL and
  // -1); 128 + N when signal N ended it. `took`: the wait's length, seconds.
  int wait_exit(double seconds, double* took = nullptr) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto until = t0 + std::chrono::duration<double>(seconds);
    while (!reaped() && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (took != nullptr) *took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!stopped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      stopped_ = true;
      return -1;
    }
    return exit_code_;
  }

  // SIGTERM, as systemd stops the unit, and the exit code (at most 30 s).
  int stop() { return signal(SIGTERM) ? wait_exit(30) : -1; }

 private:
  bool reaped() {
    if (stopped_) return true;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) != pid_) return false;
    stopped_ = true;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return true;
  }

  std::string log_;
  pid_t pid_ = -1;
  bool stopped_ = false;
  int exit_code_ = -1;
};

}  // namespace fabmark::testing
