// mogaslam's bridge protocol, shared by every native bridge (rtabmap/cpp, gmapping/cpp): little-endian binary
// messages over stdin/stdout, a request {u32 type, u64 length, payload}, a reply {u32 status, u64 length,
// payload}; status 0 is success, anything else carries an error text. A session is INIT (1) once, then any number
// of its per-frame requests (2) and queries (4, where the bridge has them), then FINISH (3), after which the bridge
// exits — or, if it serves many sessions, waits for the next INIT. The Python side is
// slam_runner/backends/bridge_process.py.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace bridge {

enum Request : uint32_t { kInit = 1, kStep = 2, kFinish = 3, kQuery = 4 };

class Reader {
 public:
  explicit Reader(const std::string &data) : data_(data) {}
  template <typename T> T get() {
    T value;
    take(&value, sizeof value);
    return value;
  }
  void take(void *target, size_t size) {
    if (offset_ + size > data_.size()) throw std::runtime_error("truncated message");
    std::memcpy(target, data_.data() + offset_, size);
    offset_ += size;
  }
  std::string rest() const { return data_.substr(offset_); }

 private:
  const std::string &data_;
  size_t offset_ = 0;
};

class Writer {
 public:
  template <typename T> void put(T value) { bytes_.append(reinterpret_cast<const char *>(&value), sizeof value); }
  void raw(const void *data, size_t size) { bytes_.append(static_cast<const char *>(data), size); }
  const std::string &bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

using Handler = std::function<std::string(const std::string &)>;

// Serves one session on stdin/stdout until FINISH (or, with `manySessions`, sessions one after the other) or until
// the client hangs up; returns the exit code. `query`, if given, answers type 4 within a session. The protocol
// keeps the real stdout: whatever the library prints goes to stderr from here on.
inline int serve(const Handler &init, const Handler &step, const Handler &finish, uint64_t maxMessage,
                 const Handler &query = nullptr, bool manySessions = false) {
  const int protocol = dup(STDOUT_FILENO);
  dup2(STDERR_FILENO, STDOUT_FILENO);
  FILE *in = stdin;
  FILE *out = fdopen(protocol, "wb");
  auto readExact = [in](void *buffer, size_t size) { return size == 0 || fread(buffer, 1, size, in) == size; };
  auto reply = [out](uint32_t status, const std::string &payload) {
    uint64_t length = payload.size();
    fwrite(&status, sizeof status, 1, out);
    fwrite(&length, sizeof length, 1, out);
    fwrite(payload.data(), 1, payload.size(), out);
    fflush(out);
  };
  bool initialised = false;
  while (true) {
    uint32_t type = 0;
    uint64_t length = 0;
    if (!readExact(&type, sizeof type) || !readExact(&length, sizeof length)) return 0;  // the client hung up
    if (length > maxMessage) {
      reply(1, "message too large");
      return 1;
    }
    std::string payload(length, '\0');
    if (!readExact(payload.data(), length)) return 1;
    try {
      if (type == kInit && !initialised) {
        reply(0, init(payload));
        initialised = true;
      } else if (type == kStep && initialised) {
        reply(0, step(payload));
      } else if (type == kQuery && initialised && query) {
        reply(0, query(payload));
      } else if (type == kFinish && initialised) {
        reply(0, finish(payload));
        if (!manySessions) return 0;
        initialised = false;
      } else {
        reply(1, "unexpected request type " + std::to_string(type));
        return 1;
      }
    } catch (const std::exception &error) {
      reply(1, error.what());
      return 1;
    }
  }
}

}  // namespace bridge
