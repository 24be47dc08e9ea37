#include "toothprep/ur/net.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "toothprep/core/error.hpp"

namespace toothprep::ur3e::net {

namespace {
std::string err(const std::string& what) { return what + ": " + std::strerror(errno); }
int ms(double s) { return s <= 0 ? 0 : static_cast<int>(s * 1000.0 + 0.999); }
}  // namespace

Socket& Socket::operator=(Socket&& o) noexcept {
  if (this != &o) { close(); fd_ = o.release(); }
  return *this;
}
void Socket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}
void Socket::shutdown() {
  if (fd_ >= 0) ::shutdown(fd_, SHUT_RDWR);
}

bool is_loopback(const std::string& host) {
  if (host == "localhost") return true;
  in_addr a{};
  if (inet_pton(AF_INET, host.c_str(), &a) != 1) return false;
  return (ntohl(a.s_addr) >> 24) == 127;
}

Socket connect_tcp(const std::string& host, std::uint16_t port, double timeout_s) {
  const std::string peer = host + ":" + std::to_string(port);
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &res) != 0 || !res)
    throw IoError("cannot resolve " + peer);
  sockaddr_in addr{};
  std::memcpy(&addr, res->ai_addr, sizeof addr);
  freeaddrinfo(res);
  Socket s(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!s.valid()) throw IoError(err("socket for " + peer));
  const int flags = fcntl(s.fd(), F_GETFL, 0);
  fcntl(s.fd(), F_SETFL, flags | O_NONBLOCK);
  int rc = ::connect(s.fd(), reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  if (rc != 0 && errno != EINPROGRESS) throw IoError(err("connect to " + peer));
  if (rc != 0) {
    pollfd p{s.fd(), POLLOUT, 0};
    rc = ::poll(&p, 1, ms(timeout_s));
    if (rc == 0) throw IoError("connect to " + peer + ": timed out");
    int so = 0;
    socklen_t len = sizeof so;
    getsockopt(s.fd(), SOL_SOCKET, SO_ERROR, &so, &len);
    if (rc < 0 || so != 0) {
      errno = so ? so : errno;
      throw IoError(err("connect to " + peer));
    }
  }
  fcntl(s.fd(), F_SETFL, flags);
  int one = 1;
  setsockopt(s.fd(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return s;
}

Socket listen_loopback(std::uint16_t port, std::uint16_t& bound_port) {
  Socket s(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!s.valid()) throw IoError(err("socket"));
  int one = 1;
  setsockopt(s.fd(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(s.fd(), reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
    throw IoError(err("bind 127.0.0.1:" + std::to_string(port)));
  if (::listen(s.fd(), 8) != 0) throw IoError(err("listen"));
  socklen_t len = sizeof a;
  getsockname(s.fd(), reinterpret_cast<sockaddr*>(&a), &len);
  bound_port = ntohs(a.sin_port);
  return s;
}

Socket accept_with_timeout(const Socket& listener, double timeout_s) {
  pollfd p{listener.fd(), POLLIN, 0};
  const int rc = ::poll(&p, 1, ms(timeout_s));
  if (rc <= 0 || !(p.revents & POLLIN)) return Socket{};
  Socket c(::accept4(listener.fd(), nullptr, nullptr, SOCK_CLOEXEC));
  if (c.valid()) {
    int one = 1;
    setsockopt(c.fd(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  return c;
}

void send_all(const Socket& s, std::span<const std::uint8_t> bytes) {
  std::size_t off = 0;
  while (off < bytes.size()) {
    const ssize_t n = ::send(s.fd(), bytes.data() + off, bytes.size() - off, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw IoError(err("send"));
    }
    off += static_cast<std::size_t>(n);
  }
}

long recv_some(const Socket& s, std::span<std::uint8_t> buf, double timeout_s) {
  pollfd p{s.fd(), POLLIN, 0};
  int rc;
  do { rc = ::poll(&p, 1, ms(timeout_s)); } while (rc < 0 && errno == EINTR);
  if (rc < 0) throw IoError(err("poll"));
  if (rc == 0) return -1;
  const ssize_t n = ::recv(s.fd(), buf.data(), buf.size(), 0);
  if (n < 0) {
    if (errno == ECONNRESET || errno == EPIPE || errno == ENOTCONN) return 0;
    if (errno == EINTR || errno == EAGAIN) return -1;
    throw IoError(err("recv"));
  }
  return static_cast<long>(n);
}

}  // namespace toothprep::ur3e::net
