// SPDX-License-Identifier: MIT
// Feeds arbitrary bytes to the control page as one HTTP connection's input: the
// request parser (cpp-httplib's, in its shared library: run, not instrumented),
// the routing, the token check, the JSON body reader and every API call (ours,
// instrumented), over a fake loop. Also the JSON body reader on the bytes alone.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "app/control/control_api.hpp"
#include "app/control/control_server.hpp"
#include "app/control/json_object.hpp"
#include "tests/unit/control/fake_control_target.hpp"

// After Eigen (through the API): httplib's headers (OpenSSL's) define macros Eigen's
// templates trip over.
#include <httplib.h>

namespace {

// One connection whose input is the fuzzer's bytes; what the server writes goes nowhere.
class BytesStream final : public httplib::Stream {
 public:
  BytesStream(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool is_readable() const override { return at_ < size_; }
  bool is_writable() const override { return true; }
  ssize_t read(char* out, std::size_t n) override {
    const std::size_t k = std::min(n, size_ - at_);
    std::memcpy(out, data_ + at_, k);
    at_ += k;
    return static_cast<ssize_t>(k);
  }
  ssize_t write(const char*, std::size_t n) override { return static_cast<ssize_t>(n); }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 40000;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 8080;
  }
  socket_t socket() const override { return INVALID_SOCKET; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

class FuzzedServer final : public httplib::Server {
 public:
  void serve(httplib::Stream& s) {
    bool closed = false;
    // Requests on one connection until its bytes end (keep-alive as a client may).
    while (s.is_readable() && process_request(s, false, closed, nullptr) && !closed) {
    }
  }
};

struct Fixture {
  fabmark::control::testing::FakeControlTarget target;
  fabmark::control::ControlApi api;
  FuzzedServer server;
  Fixture() : api(target, make_options()) {
    target.slots = 0;  // uploads stop at "library full": nothing is written (fuzz_upload_reader decodes them)
    server.set_payload_max_length(api.options().max_upload_bytes + 1);
    fabmark::control::install_routes(server, api);
  }
  static fabmark::control::ControlApiOptions make_options() {
    fabmark::control::ControlApiOptions o;
    o.token = "0123456789abcdef0123456789abcdef";  // the token path runs; the seeds carry it
    return o;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture fixture;
  BytesStream stream(data, size);
  fixture.server.serve(stream);
  (void)fabmark::control::JsonObject::parse(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
