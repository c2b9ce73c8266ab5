// SPDX-License-Identifier: MIT
// HTTP/1.1 spoken as raw bytes on a loopback socket: the control page's tests send
// exactly the request line they mean (a traversal stays as written) and read the
// whole reply.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

namespace fabmark::control::testing {

struct Reply {
  int status = 0;
  std::string head, body;
  [[nodiscard]] bool has_header(const std::string& line) const { return head.find(line) != std::string::npos; }
};

// One request on a fresh connection ("Connection: close"), the whole reply read.
inline Reply raw(int port, const std::string& request) {
  Reply r;
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return r;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  // A server that never answers fails the test in 20 s instead of hanging it.
  const timeval limit{20, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &limit, sizeof limit);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return r;
  }
  std::size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // the server may answer (413) and close before it read everything
    sent += static_cast<std::size_t>(n);
  }
  std::string all;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    all.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  const auto split = all.find("\r\n\r\n");
  if (all.size() < 12 || split == std::string::npos) return r;
  r.status = std::atoi(all.c_str() + 9);
  r.head = all.substr(0, split);
  r.body = all.substr(split + 4);
  return r;
}

inline Reply call(int port, const std::string& method, const std::string& path, const std::string& body = "",
                  const std::string& extra_headers = "", const std::string& type = "application/json") {
  std::string req = method + " " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n" + extra_headers;
  if (!body.empty() || method == "POST")
    req += "Content-Type: " + type + "\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  return raw(port, req + "\r\n" + body);
}

// The message of an error reply {"error": "..."}, its escapes undone.
inline std::string error_message(const std::string& body) {
  const std::string tag = "{\"error\": \"";
  if (body.rfind(tag, 0) != 0) return {};
  std::string out;
  for (std::size_t i = tag.size(); i < body.size() && body[i] != '"'; ++i) {
    if (body[i] == '\\' && i + 1 < body.size()) ++i;
    out += body[i];
  }
  return out;
}

}  // namespace fabmark::control::testing
