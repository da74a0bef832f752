#include "ground/sequence_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include "ground/bytes.hpp"
#include "ground/error.hpp"

namespace swarmsat::ground {
namespace {

std::string sys_error(const std::string& what, const std::string& path) {
  return path + ": " + what + ": " + std::strerror(errno);
}

// Closes an fd on every path out.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  int release() {
    const int f = fd_;
    fd_ = -1;
    return f;
  }

 private:
  int fd_;
};

std::string dir_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

// Reads the whole file; nullopt when it does not exist.
std::optional<std::string> read_all(const std::string& path) {
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) {
    if (errno == ENOENT) return std::nullopt;
    throw IoError(sys_error("cannot open the sequence file", path));
  }
  std::string text;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd.get(), buf, sizeof(buf));
    if (n < 0) {
      if (errno == EINTR) continue;
      throw IoError(sys_error("cannot read the sequence file", path));
    }
    if (n == 0) break;
    text.append(buf, static_cast<size_t>(n));
    if (text.size() > (1u << 20)) throw InputError(path + ": not a sequence file (over 1 MiB)");
  }
  return text;
}

void write_all(int fd, const std::string& text, const std::string& path) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw IoError(sys_error("cannot write", path));
    }
    done += static_cast<size_t>(n);
  }
}

// Replaces `path` by `text` so that a crash at any point leaves either the
// old file or the new one, and the new one is on disk when this returns.
void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    Fd fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600));
    if (fd.get() < 0) throw IoError(sys_error("cannot create", tmp));
    write_all(fd.get(), text, tmp);
    if (::fsync(fd.get()) != 0) throw IoError(sys_error("fsync failed", tmp));
    if (::close(fd.release()) != 0) throw IoError(sys_error("close failed", tmp));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0)
    throw IoError(sys_error("cannot rename over", path));
  // The rename is durable only once the directory is.
  const std::string dir = dir_of(path);
  Fd d(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (d.get() < 0 || ::fsync(d.get()) != 0)
    throw IoError(sys_error("fsync of the directory failed", dir));
}

// Holds flock(LOCK_EX) on PATH.lock for its lifetime. The lock is on a
// separate file because the data file is replaced by rename: a lock on it
// would be on an inode that another process no longer opens.
class ExclusiveLock {
 public:
  explicit ExclusiveLock(const std::string& path) : fd_(-1) {
    const std::string lock = path + ".lock";
    fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    if (fd_ < 0) throw IoError(sys_error("cannot open the lock file", lock));
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno == EINTR) continue;
      const std::string msg = sys_error("cannot lock", lock);
      ::close(fd_);
      throw IoError(msg);
    }
  }
  ExclusiveLock(const ExclusiveLock&) = delete;
  ExclusiveLock& operator=(const ExclusiveLock&) = delete;
  ~ExclusiveLock() { ::close(fd_); }  // closing releases the lock

 private:
  int fd_;
};

}  // namespace

SequenceMap parse_sequence_text(std::string_view text, const std::string& name) {
  if (text.empty())
    throw InputError(name +
                     ": the sequence file is empty (damaged?); it is not reset to 0 "
                     "automatically: restore it from a backup, or delete it only if no "
                     "command was ever signed with this key");
  SequenceMap m;
  int line_no = 0;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view t = trim(text.substr(start, end - start));
    start = end + 1;
    ++line_no;
    const std::string where = name + ":" + std::to_string(line_no);
    if (t.empty() || t.front() == '#') continue;
    const size_t sp = t.find_first_of(" \t");
    if (sp == std::string_view::npos)
      throw InputError(where + ": corrupt sequence file: expected '0xID LAST', got '" +
                       std::string(t) + "'");
    const std::string_view id_text = t.substr(0, sp);
    const std::string_view seq_text = trim(t.substr(sp));
    if (id_text.size() < 3 || id_text.size() > 4 || id_text[0] != '0' ||
        (id_text[1] != 'x' && id_text[1] != 'X') ||
        seq_text.find_first_of(" \t") != std::string_view::npos)
      throw InputError(where + ": corrupt sequence file: expected '0xID LAST', got '" +
                       std::string(t) + "'");
    uint64_t id = 0, seq = 0;
    try {
      id = parse_uint(id_text, 0xFF, "satellite id");
      if (seq_text.size() > 1 && seq_text[0] == '0')
        throw InputError("sequence: leading zero in '" + std::string(seq_text) + "'");
      if (seq_text.size() > 1 && (seq_text[1] == 'x' || seq_text[1] == 'X'))
        throw InputError("sequence: decimal expected");
      seq = parse_uint(seq_text, UINT32_MAX, "sequence");
    } catch (const InputError& e) {
      throw InputError(where + ": corrupt sequence file: " + e.what());
    }
    if (!m.emplace(static_cast<uint8_t>(id), static_cast<uint32_t>(seq)).second)
      throw InputError(where + ": corrupt sequence file: satellite " + std::string(id_text) +
                       " appears twice");
  }
  return m;
}

std::string format_sequence_text(const SequenceMap& m) {
  std::string s =
      "# swarmsat-ground sequence file: per satellite id, the last command sequence number used.\n"
      "# Keep it (and a backup); never lower a number: the satellite refuses any number it has\n"
      "# already seen, and an old frame could be replayed if the numbers went back.\n";
  for (const auto& [id, seq] : m) {
    char line[32];
    std::snprintf(line, sizeof(line), "0x%02x %u\n", id, seq);
    s += line;
  }
  return s;
}

SequenceMap read_sequence_file(const std::string& path) {
  ExclusiveLock lock(path);
  const std::optional<std::string> text = read_all(path);
  return text ? parse_sequence_text(*text, path) : SequenceMap{};
}

uint32_t take_sequence(const std::string& path, uint8_t satellite_id,
                       std::optional<uint32_t> requested) {
  ExclusiveLock lock(path);
  const std::optional<std::string> text = read_all(path);
  SequenceMap m = text ? parse_sequence_text(*text, path) : SequenceMap{};
  const auto it = m.find(satellite_id);
  const uint32_t last = it == m.end() ? 0 : it->second;
  char sat[8];
  std::snprintf(sat, sizeof(sat), "0x%02x", satellite_id);
  uint32_t next = 0;
  if (requested) {
    if (*requested <= last)
      throw InputError("--seq " + std::to_string(*requested) + ": must be greater than " +
                       std::to_string(last) + ", the last sequence used for satellite " + sat +
                       " (" + path + ")");
    next = *requested;
  } else {
    if (last == UINT32_MAX)
      throw InputError(std::string("satellite ") + sat +
                       ": sequence numbers exhausted; provision a new key");
    next = last + 1;
  }
  m[satellite_id] = next;
  write_atomically(path, format_sequence_text(m));
  return next;
}

}  // namespace swarmsat::ground
