#pragma once
/// \file
/// Minimal POSIX TCP helpers: RAII socket, connect with timeout, loopback listener, send-all,
/// receive with timeout. Errors are toothprep::IoError naming the peer and errno.

#include <cstdint>
#include <span>
#include <string>

namespace toothprep::ur3e::net {

/// Owns a file descriptor; closes it on destruction.
class Socket {
 public:
  Socket() = default;
  explicit Socket(int fd) : fd_(fd) {}
  Socket(Socket&& o) noexcept : fd_(o.release()) {}
  Socket& operator=(Socket&& o) noexcept;
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
  ~Socket() { close(); }
  int fd() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int release() { int f = fd_; fd_ = -1; return f; }
  void close();
  /// shutdown(SHUT_RDWR) without closing: wakes a thread blocked in poll/recv on this socket.
  void shutdown();

 private:
  int fd_ = -1;
};

/// Connects to host:port (IPv4 dotted quad or name) within timeout_s; TCP_NODELAY set.
Socket connect_tcp(const std::string& host, std::uint16_t port, double timeout_s);
/// Listens on 127.0.0.1:port (0 = ephemeral). `bound_port` receives the actual port.
Socket listen_loopback(std::uint16_t port, std::uint16_t& bound_port);
/// Waits up to timeout_s for a connection; returns an invalid socket on timeout.
Socket accept_with_timeout(const Socket& listener, double timeout_s);
/// Sends every byte (MSG_NOSIGNAL); throws IoError if the peer is gone.
void send_all(const Socket& s, std::span<const std::uint8_t> bytes);
/// Receives what is available within timeout_s. Returns the byte count, 0 on orderly close, -1 on
/// timeout; throws IoError on a socket error (a reset counts as close and returns 0).
long recv_some(const Socket& s, std::span<std::uint8_t> buf, double timeout_s);
/// True if `host` is a loopback IPv4 address (127.0.0.0/8) or "localhost".
bool is_loopback(const std::string& host);

}  // namespace toothprep::ur3e::net
