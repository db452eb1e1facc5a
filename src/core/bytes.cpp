#include "headstart/core/bytes.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>

namespace headstart {

namespace {

// send() where the descriptor is a socket (no SIGPIPE when the reader is gone), write()
// where it is a pipe.
bool sendAll(int fd, const char* data, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    ssize_t n = ::send(fd, data + done, size - done, MSG_NOSIGNAL);
    if (n < 0 && errno == ENOTSOCK) n = ::write(fd, data + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

bool readExactly(int fd, char* data, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::read(fd, data + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

bool sendMessage(int fd, const std::string& bytes) {
  const std::uint64_t size = bytes.size();
  std::string framed(reinterpret_cast<const char*>(&size), sizeof size);
  framed += bytes;
  return sendAll(fd, framed.data(), framed.size());
}

bool receiveMessage(int fd, std::string& bytes) {
  std::uint64_t size = 0;
  if (!readExactly(fd, reinterpret_cast<char*>(&size), sizeof size)) return false;
  if (size > (std::uint64_t{1} << 34)) return false;  // not a message of ours
  bytes.resize(size);
  return readExactly(fd, bytes.data(), bytes.size());
}

}  // namespace headstart
