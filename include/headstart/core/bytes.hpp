// Values as bytes, for results that cross a process boundary (a forked solver, an LNS worker,
// an MPI rank): fixed-size fields as they are in memory, strings and vectors with their
// lengths first. Both ends are the same program on the same kind of machine.
#pragma once

#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace headstart {

class ByteWriter {
 public:
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void put(const T& v) { bytes.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void put(const std::string& s) {
    put(s.size());
    bytes += s;
  }
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void put(const std::vector<T>& v) {
    put(v.size());
    bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::string bytes;
};

class ByteReader {
 public:
  explicit ByteReader(const std::string& b) : bytes_(b) {}
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void get(T& v) {
    need(sizeof v);
    std::memcpy(&v, bytes_.data() + pos_, sizeof v);
    pos_ += sizeof v;
  }
  void get(std::string& s) {
    std::size_t n = 0;
    get(n);
    need(n);
    s.assign(bytes_, pos_, n);
    pos_ += n;
  }
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void get(std::vector<T>& v) {
    std::size_t n = 0;
    get(n);
    if (n > (bytes_.size() - pos_) / sizeof(T)) throw std::runtime_error("truncated message");
    v.resize(n);
    if (n) std::memcpy(v.data(), bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  bool atEnd() const { return pos_ == bytes_.size(); }

 private:
  void need(std::size_t n) const {
    if (n > bytes_.size() - pos_) throw std::runtime_error("truncated message");
  }
  const std::string& bytes_;
  std::size_t pos_ = 0;
};

/// Writes one message on a pipe or socket: its length, then its bytes; false when the other
/// end is gone.
bool sendMessage(int fd, const std::string& bytes);
/// Reads one whole message written by sendMessage (blocking until it is all there); false at
/// the end of the stream or when the writer died mid-message.
bool receiveMessage(int fd, std::string& bytes);

}  // namespace headstart
