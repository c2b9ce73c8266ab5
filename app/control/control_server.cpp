// SPDX-License-Identifier: MIT
#include "app/control/control_server.hpp"

#include <arpa/inet.h>
#include <httplib.h>
#include <sys/socket.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "app/cli/json_text.hpp"

namespace fabmark::control {

bool is_loopback(const std::string& address) noexcept {
  if (address == "localhost") return true;
  in_addr v4{};
  if (::inet_pton(AF_INET, address.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (::inet_pton(AF_INET6, address.c_str(), &v6) == 1) return IN6_IS_ADDR_LOOPBACK(&v6) != 0;
  return false;
}

void install_routes(httplib::Server& server, ControlApi& api) {
  const auto serve = [&api](const httplib::Request& req, httplib::Response& res) {
    const std::string authorization = req.get_header_value("Authorization");
    const HttpReply out = api.handle({req.method, req.path, authorization, req.body});
    res.status = out.status;
    for (const auto& [name, value] : out.headers) res.set_header(name, value);
    res.set_content(out.body, out.content_type);
  };
  // Every method reaches the API, which answers 405 where a path does not take it.
  server.Get(".*", serve);
  server.Post(".*", serve);
  server.Put(".*", serve);
  server.Patch(".*", serve);
  server.Delete(".*", serve);
  server.Options(".*", serve);
  server.set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Referrer-Policy", "no-referrer");
    res.set_header(
        "Content-Security-Policy",
        "default-src 'self'; img-src 'self' blob:; style-src 'self' 'unsafe-inline'; frame-ancestors 'none'");
  });
  // What the parser refuses before any route (a bad request line, a body over the
  // limit) gets a JSON body too; the API's own errors keep theirs.
  server.set_error_handler(httplib::Server::HandlerWithResponse([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    const char* why = res.status == 413   ? "the request is larger than the control page takes"
                      : res.status == 414 ? "the request's path is too long"
                      : res.status == 404 ? "no such page"
                                          : "the request could not be read as HTTP";
    res.set_content("{\"error\": " + cli::json_quote(why) + "}\n", "application/json");
    return httplib::Server::HandlerResponse::Handled;
  }));
}

Result<std::unique_ptr<ControlServer>> ControlServer::start(ControlApi& api, const ControlServerOptions& options) {
  if (!is_loopback(options.address) && api.options().token.empty())
    return Status::error(ErrorCode::invalid_argument,
                         "control page: listening on %s (beyond loopback) needs a token; give control_token_file",
                         options.address.c_str());
  if (options.port < 0 || options.port > 65535)
    return Status::error(ErrorCode::out_of_range, "control page: port %d is not between 0 and 65535", options.port);
  std::unique_ptr<ControlServer> s(new ControlServer());
  s->server_ = std::make_unique<httplib::Server>();
  httplib::Server& server = *s->server_;
  const int threads = options.threads;
  server.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  // SO_REUSEADDR alone (a restart binds at once), not httplib's default
  // SO_REUSEPORT: a second daemon on the same port must be refused, not share it.
  server.set_socket_options([](socket_t sock) {
    const int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  server.set_read_timeout(5, 0);
  server.set_write_timeout(5, 0);
  // Long enough to carry the page's polls (every 0.3-0.5 s), short enough that an
  // idle browser tab frees its threads.
  server.set_keep_alive_timeout(2);
  // The largest body the API takes (an upload) and a little: beyond it the parser
  // answers 413 without reading it.
  server.set_payload_max_length(api.options().max_upload_bytes + 1);
  install_routes(server, api);
  errno = 0;
  if (options.port == 0) {
    s->port_ = server.bind_to_any_port(options.address);
    if (s->port_ <= 0)
      return Status::error(ErrorCode::io_error, "control page: cannot listen on %s (%s)", options.address.c_str(),
                           errno != 0 ? std::strerror(errno) : "not an address");
  } else {
    if (!server.bind_to_port(options.address, options.port))
      return Status::error(ErrorCode::io_error, "control page: cannot listen on %s port %d (%s)",
                           options.address.c_str(), options.port,
                           errno != 0 ? std::strerror(errno) : "not an address, or the port is taken");
    s->port_ = options.port;
  }
  s->address_ = options.address;
  std::atomic<bool>& ended = s->ended_;
  s->thread_ = std::thread([&server, &ended] {
    server.listen_after_bind();
    ended = true;
  });
  // httplib's stop() does nothing to a server not yet running: wait until it runs
  // (or has already given up), so that a stop right after start is never lost.
  while (!server.is_running() && !ended.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (!server.is_running())
    return Status::error(ErrorCode::io_error, "control page: the server on %s stopped as it started",
                         options.address.c_str());
  return s;
}

ControlServer::~ControlServer() {
  if (server_) server_->stop();
  if (thread_.joinable()) thread_.join();
}

std::string ControlServer::url() const {
  const bool v6 = address_.find(':') != std::string::npos;
  return "http://" + (v6 ? "[" + address_ + "]" : address_) + ":" + std::to_string(port_) + "/";
}

}  // namespace fabmark::control
