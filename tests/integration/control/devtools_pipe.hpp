// SPDX-License-Identifier: MIT
// Headless Chromium driven over the DevTools protocol on a pipe
// (--remote-debugging-pipe: the browser reads commands from fd 3 and writes
// replies to fd 4, each a JSON message ended by a NUL byte), so the test needs no
// WebSocket client. Only what the control page's browser test uses: open a page,
// evaluate script in it, click at a point, take a screenshot.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <vector>

namespace fabmark::control::testing {

// The text of the JSON string after "key": in `json` (escapes \" and \\ undone), or "".
inline std::string json_string_at(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\":\"";
  const auto at = json.find(tag);
  if (at == std::string::npos) return {};
  std::string out;
  for (std::size_t i = at + tag.size(); i < json.size(); ++i) {
    if (json[i] == '"') return out;
    if (json[i] == '\\' && i + 1 < json.size()) ++i;
    out += json[i];
  }
  return {};
}

inline std::string base64_decode(const std::string& in) {
  std::string out;
  unsigned buffer = 0;
  int bits = 0;
  for (const char c : in) {
    int v;
    if (c >= 'A' && c <= 'Z')
      v = c - 'A';
    else if (c >= 'a' && c <= 'z')
      v = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      v = c - '0' + 52;
    else if (c == '+')
      v = 62;
    else if (c == '/')
      v = 63;
    else
      continue;  // padding
    buffer = (buffer << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((buffer >> bits) & 0xff);
    }
  }
  return out;
}

// The chromium binary on PATH, or "".
inline std::string find_chromium() {
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "/usr/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const auto end = dirs.find(':', start);
    const std::string dir = dirs.substr(start, end == std::string::npos ? std::string::npos : end - start);
    for (const char* name : {"chromium", "chromium-browser"}) {
      const std::string candidate = dir + "/" + name;
      if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    }
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return {};
}

class DevToolsPipe {
 public:
  DevToolsPipe(const std::string& chromium, const std::string& profile_dir) {
    int to_browser[2], from_browser[2];
    if (::pipe2(to_browser, O_CLOEXEC) != 0 || ::pipe2(from_browser, O_CLOEXEC) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      // Moved above 10 first: a pipe end may itself be fd 3 or 4 (dup2 onto
      // itself would keep FD_CLOEXEC), then dup2 (which clears it) to 3 and 4.
      const int in = ::fcntl(to_browser[0], F_DUPFD_CLOEXEC, 10), out = ::fcntl(from_browser[1], F_DUPFD_CLOEXEC, 10);
      ::dup2(in, 3);
      ::dup2(out, 4);
      const int devnull = ::open("/dev/null", O_WRONLY);
      if (devnull >= 0) ::dup2(devnull, 2);  // Chromium's own chatter
      const std::string profile = "--user-data-dir=" + profile_dir;
      ::execl(chromium.c_str(), chromium.c_str(), "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
              "--disable-background-networking", "--disable-component-update", "--disable-sync",
              "--window-size=412,915", profile.c_str(), "--remote-debugging-pipe", "about:blank",
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(to_browser[0]);
    ::close(from_browser[1]);
    write_fd_ = to_browser[1];
    read_fd_ = from_browser[0];
  }
  ~DevToolsPipe() {
    if (write_fd_ >= 0) ::close(write_fd_);
    if (read_fd_ >= 0) ::close(read_fd_);
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  DevToolsPipe(const DevToolsPipe&) = delete;
  DevToolsPipe& operator=(const DevToolsPipe&) = delete;

  // Sends `method` with `params` (a JSON object) to the session (empty: the
  // browser) and returns the reply to it; "" after `seconds` without one.
  std::string call(const std::string& method, const std::string& params = "{}", const std::string& session = "",
                   int seconds = 60) {
    const int id = ++next_id_;
    std::string message = "{\"id\":" + std::to_string(id) + ",\"method\":\"" + method + "\",\"params\":" + params;
    if (!session.empty()) message += ",\"sessionId\":\"" + session + "\"";
    message += "}";
    message += '\0';
    std::size_t sent = 0;
    while (sent < message.size()) {
      const ssize_t n = ::write(write_fd_, message.data() + sent, message.size() - sent);
      if (n <= 0) return {};
      sent += static_cast<std::size_t>(n);
    }
    const std::string mine = "{\"id\":" + std::to_string(id) + ",";
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    for (;;) {
      // Events and replies to others are skipped.
      for (auto end = buffer_.find('\0'); end != std::string::npos; end = buffer_.find('\0')) {
        std::string m = buffer_.substr(0, end);
        buffer_.erase(0, end + 1);
        if (m.rfind(mine, 0) == 0) return m;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
      if (left.count() <= 0) return {};
      pollfd p{read_fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return {};
      char chunk[1 << 16];
      const ssize_t n = ::read(read_fd_, chunk, sizeof chunk);
      if (n <= 0) return {};
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  // A page target attached in flat mode: its session id, or "".
  std::string open_page(const std::string& url) {
    const std::string created = call("Target.createTarget", "{\"url\":\"about:blank\"}");
    const std::string target = json_string_at(created, "targetId");
    if (target.empty()) return {};
    const std::string attached = call("Target.attachToTarget", "{\"targetId\":\"" + target + "\",\"flatten\":true}");
    const std::string session = json_string_at(attached, "sessionId");
    if (session.empty()) return {};
    call("Page.enable", "{}", session);
    call("Page.navigate", "{\"url\":\"" + url + "\"}", session);
    return session;
  }

  // The page's value of `expression` as a string (String(value)); "" if it threw.
  std::string evaluate(const std::string& session, const std::string& expression) {
    std::string quoted;
    for (const char c : "String(" + expression + ")") {
      if (c == '"' || c == '\\') quoted += '\\';
      quoted += c;
    }
    return json_string_at(
        call("Runtime.evaluate", "{\"expression\":\"" + quoted + "\",\"returnByValue\":true}", session), "value");
  }

  // A left click at page point (x, y), pressed and released as a finger or mouse does.
  void click(const std::string& session, double x, double y) {
    const std::string at = ",\"x\":" + std::to_string(x) + ",\"y\":" + std::to_string(y);
    call("Input.dispatchMouseEvent", "{\"type\":\"mouseMoved\"" + at + "}", session);
    call("Input.dispatchMouseEvent", "{\"type\":\"mousePressed\",\"button\":\"left\",\"clickCount\":1" + at + "}",
         session);
    call("Input.dispatchMouseEvent", "{\"type\":\"mouseReleased\",\"button\":\"left\",\"clickCount\":1" + at + "}",
         session);
  }

  // The page as a PNG, or "".
  std::string screenshot(const std::string& session) {
    return base64_decode(json_string_at(call("Page.captureScreenshot", "{\"format\":\"png\"}", session), "data"));
  }

  [[nodiscard]] bool started() const noexcept { return pid_ > 0 && read_fd_ >= 0; }

 private:
  pid_t pid_ = -1;
  int write_fd_ = -1, read_fd_ = -1;
  int next_id_ = 0;
  std::string buffer_;
};

}  // namespace fabmark::control::testing
