// SPDX-License-Identifier: MIT
// The control page's HTTP server (cpp-httplib, README's dependency table): the
// ControlApi on a socket, served by a small pool of ordinary threads (never the
// loop's real-time ones; the API reaches the loop only through its mailboxes).
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "app/control/control_api.hpp"
#include "platform/status.hpp"

namespace httplib {
class Server;
}

namespace fabmark::control {

struct ControlServerOptions {
  std::string address = "127.0.0.1";  // beyond loopback only with a token (the API's)
  int port = 8080;                    // 0: any free port (port() says which)
  // httplib holds a thread per open connection for its keep-alive time: a
  // browser opens up to six to one host, so fewer threads make its requests queue.
  int threads = 8;
};

// Whether `address` is a loopback address (127.0.0.0/8, ::1, "localhost").
bool is_loopback(const std::string& address) noexcept;

// Every route of the API on `server`, with the page's security headers and JSON
// bodies for the errors the HTTP parser itself answers (400, 413, ...).
void install_routes(httplib::Server& server, ControlApi& api);

class ControlServer {
 public:
  // Binds and starts serving. Refused: an address beyond loopback with no token,
  // an address that is not one, a port in use (the message says which).
  static Result<std::unique_ptr<ControlServer>> start(ControlApi& api, const ControlServerOptions& options);
  ~ControlServer();  // stops serving, joins
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  [[nodiscard]] int port() const noexcept { return port_; }
  [[nodiscard]] std::string url() const;

 private:
  ControlServer() = default;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  std::atomic<bool> ended_{false};  // the serving thread returned
  std::string address_;
  int port_ = 0;
};

}  // namespace fabmark::control
