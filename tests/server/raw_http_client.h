// A raw TCP client for the server's hardening tests: a chosen loopback source address, bytes
// sent piecemeal, answers read with a deadline, and whether the server closed the connection.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

namespace gairl::test {

class RawConnection {
 public:
  // Connects from `source` (any 127.x.y.z: Linux answers the whole 127/8 on loopback).
  RawConnection(int port, const std::string& source = "127.0.0.1") {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    inet_pton(AF_INET, source.c_str(), &a.sin_addr);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      close();
      return;
    }
    const int one = 1;
    setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    a.sin_port = htons(static_cast<uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) close();
  }
  ~RawConnection() { close(); }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  bool ok() const { return fd_ >= 0; }
  // False once the server has closed or reset the connection.
  bool send(std::string_view data) {
    while (fd_ >= 0 && !data.empty()) {
      const ssize_t n = ::send(fd_, data.data(), data.size(), MSG_NOSIGNAL);
      if (n <= 0) return false;
      data.remove_prefix(static_cast<size_t>(n));
    }
    return fd_ >= 0;
  }
  // Reads until one complete answer (by Content-Length), the server closes, or `timeout_s`.
  std::string response(double timeout_s = 5) {
    std::string in;
    const auto end = deadline(timeout_s);
    while (fd_ >= 0) {
      const size_t head = in.find("\r\n\r\n");
      if (head != std::string::npos) {
        if (in.rfind("HTTP/1.1 1", 0) == 0) break;  // 100 Continue: nothing follows yet
        const size_t cl = in.find("Content-Length: ");
        if (cl != std::string::npos && cl < head &&
            in.size() >= head + 4 + std::strtoul(in.c_str() + cl + 16, nullptr, 10))
          break;
      }
      char buf[4096];
      const ssize_t n = read_some(buf, sizeof buf, end);
      if (n <= 0) break;
      in.append(buf, static_cast<size_t>(n));
    }
    return in;
  }
  // True when the server closes (or resets) the connection within `timeout_s`; what it sends
  // meanwhile is dropped.
  bool closed_within(double timeout_s) {
    const auto end = deadline(timeout_s);
    char buf[4096];
    for (;;) {
      const ssize_t n = read_some(buf, sizeof buf, end);
      if (n == 0 || (n < 0 && errno != ETIMEDOUT)) return true;
      if (n < 0) return false;
    }
  }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  using Clock = std::chrono::steady_clock;
  static Clock::time_point deadline(double s) {
    return Clock::now() +
           std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }
  // > 0 bytes, 0 at the server's close, -1 with errno (ETIMEDOUT at the deadline).
  ssize_t read_some(char* buf, size_t size, Clock::time_point end) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()).count();
    pollfd p{fd_, POLLIN, 0};
    if (fd_ < 0 || ::poll(&p, 1, static_cast<int>(std::max<int64_t>(0, left))) <= 0) {
      errno = ETIMEDOUT;
      return -1;
    }
    const ssize_t n = ::recv(fd_, buf, size, 0);
    if (n < 0 && errno == ETIMEDOUT) errno = ECONNRESET;
    return n;
  }
  int fd_ = -1;
};

// The status of an HTTP answer ("HTTP/1.1 413 …" → 413), -1 if there is none.
inline int raw_status(const std::string& response) {
  if (response.rfind("HTTP/1.", 0) != 0 || response.size() < 12) return -1;
  return std::atoi(response.c_str() + 9);
}

// How often `name: ` starts a header line of `response`.
inline int raw_header_count(const std::string& response, const std::string& name) {
  const std::string head = response.substr(0, response.find("\r\n\r\n"));
  int n = 0;
  for (size_t p = head.find("\r\n" + name + ":"); p != std::string::npos;
       p = head.find("\r\n" + name + ":", p + 1))
    ++n;
  return n;
}

}  // namespace gairl::test
