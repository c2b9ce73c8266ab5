// SPDX-License-Identifier: MIT
// fabmarkd as a child process for the control page's tests: started with a config,
// its stderr kept in a file (where it prints the control page's address and, the
// once, its token), stopped with SIGTERM as systemd stops it.
#pragma once

#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace fabmark::control::testing {

class DaemonProcess {
 public:
  // `one_cpu`: the daemon kept to the first CPU, so that another program the test
  // runs (a browser) is not starved by the loop's real-time threads.
  DaemonProcess(const std::string& config, const std::string& log, bool one_cpu = false) : log_(log) {
    pid_ = ::fork();
    if (pid_ == 0) {
      if (one_cpu && ::sysconf(_SC_NPROCESSORS_ONLN) > 1) {
        cpu_set_t first;
        CPU_ZERO(&first);
        CPU_SET(0, &first);
        ::sched_setaffinity(0, sizeof first, &first);  // inherited by its threads
      }
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (fd >= 0) ::dup2(fd, 2);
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
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        stopped_ = true;
        return 0;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return 0;
  }

  // SIGTERM and the exit status (-1: killed by a signal or not waited for).
  int stop() {
    if (stopped_) return -1;
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    stopped_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  std::string log_;
  pid_t pid_ = -1;
  bool stopped_ = false;
};

}  // namespace fabmark::control::testing
