#include "io/checkpoint.h"

#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <regex>
#include <stdexcept>

#include "io/atomic_file.h"

namespace vksph::io {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'V', 'K', 'S', 'P', 'H', 'C', 'K', 'P'};

void put_u32(std::string& s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}
void put_u64(std::string& s, uint64_t v) {
  for (int i = 0; i < 8; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}
void put_f64(std::string& s, double d) {
  uint64_t v;
  std::memcpy(&v, &d, 8);
  put_u64(s, v);
}

uint32_t crc_of(const char* p, size_t n) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib's length is uInt: feed large buffers in pieces.
  while (n > 0) {
    const uInt chunk = static_cast<uInt>(std::min<size_t>(n, 1u << 30));
    crc = crc32(crc, reinterpret_cast<const Bytef*>(p), chunk);
    p += chunk;
    n -= chunk;
  }
  return static_cast<uint32_t>(crc);
}

class Reader {
 public:
  Reader(const std::string& b, size_t end, const std::string& what) : b_(b), end_(end), what_(what) {}
  uint64_t u(int bytes) {
    need(static_cast<size_t>(bytes));
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(b_[pos_ + i])) << (8 * i);
    pos_ += static_cast<size_t>(bytes);
    return v;
  }
  double f64() {
    uint64_t v = u(8);
    double d;
    std::memcpy(&d, &v, 8);
    return d;
  }
  std::string bytes(uint64_t n) {
    need(n);
    std::string s = b_.substr(pos_, static_cast<size_t>(n));
    pos_ += static_cast<size_t>(n);
    return s;
  }
  void need(uint64_t n) const {
    if (n > end_ - pos_) throw std::runtime_error(what_ + ": checkpoint is truncated");
  }
  size_t pos() const { return pos_; }

 private:
  const std::string& b_;
  size_t end_;
  size_t pos_ = 0;
  const std::string& what_;
};

struct Found {
  uint64_t step;
  fs::path path;
};

// Checkpoint files in dir, newest step first.
std::vector<Found> list_checkpoints(const fs::path& dir) {
  std::vector<Found> out;
  std::error_code ec;
  static const std::regex re("ckpt_([0-9]{12,20})\\.bin");
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (std::regex_match(name, m, re)) out.push_back({std::stoull(m[1].str()), e.path()});
  }
  std::sort(out.begin(), out.end(), [](const Found& a, const Found& b) { return a.step > b.step; });
  return out;
}

std::optional<Checkpoint> try_load(const fs::path& p) {
  try {
    return parse_checkpoint(read_file(p.string()), p.string());
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

std::string checkpoint_file_name(uint64_t step) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "ckpt_%012llu.bin", static_cast<unsigned long long>(step));
  return buf;
}

std::string serialize_checkpoint(const Checkpoint& c) {
  size_t total = 128 + c.scene_hash.size();
  for (const auto& [name, data] : c.blobs) total += 12 + name.size() + data.size();
  std::string s;
  s.reserve(total);
  s.append(kMagic, sizeof kMagic);
  put_u32(s, kCheckpointVersion);
  put_u32(s, 0);
  put_u32(s, static_cast<uint32_t>(c.scene_hash.size()));
  s += c.scene_hash;
  put_u64(s, c.step);
  put_f64(s, c.time);
  put_f64(s, c.dt);
  put_u64(s, c.frame_index);
  put_u64(s, c.rng_state);
  put_u64(s, c.blobs.size());
  for (const auto& [name, data] : c.blobs) {
    put_u32(s, static_cast<uint32_t>(name.size()));
    s += name;
    put_u64(s, data.size());
    s.append(reinterpret_cast<const char*>(data.data()), data.size());
  }
  put_u32(s, crc_of(s.data(), s.size()));
  return s;
}

Checkpoint parse_checkpoint(const std::string& b, const std::string& what) {
  if (b.size() < sizeof kMagic + 12 || std::memcmp(b.data(), kMagic, sizeof kMagic) != 0)
    throw std::runtime_error(what + ": not a vksph checkpoint (bad magic or too short)");
  const size_t body = b.size() - 4;
  uint32_t stored = 0;
  for (int i = 0; i < 4; ++i) stored |= static_cast<uint32_t>(static_cast<uint8_t>(b[body + i])) << (8 * i);
  if (crc_of(b.data(), body) != stored) throw std::runtime_error(what + ": checkpoint CRC mismatch (corrupt or truncated)");

  Reader r(b, body, what);
  r.bytes(sizeof kMagic);
  const uint64_t version = r.u(4);
  if (version != kCheckpointVersion)
    throw std::runtime_error(what + ": checkpoint version " + std::to_string(version) + ", expected " +
                             std::to_string(kCheckpointVersion));
  r.u(4);
  Checkpoint c;
  c.scene_hash = r.bytes(r.u(4));
  c.step = r.u(8);
  c.time = r.f64();
  c.dt = r.f64();
  c.frame_index = r.u(8);
  c.rng_state = r.u(8);
  const uint64_t n = r.u(8);
  for (uint64_t i = 0; i < n; ++i) {
    std::string name = r.bytes(r.u(4));
    const std::string data = r.bytes(r.u(8));
    c.blobs[name].assign(data.begin(), data.end());
  }
  if (r.pos() != body) throw std::runtime_error(what + ": checkpoint has trailing bytes");
  return c;
}

void write_checkpoint(const std::string& dir, const Checkpoint& ckpt) {
  const fs::path d(dir);
  std::error_code ec;
  fs::create_directories(d, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create checkpoint directory: " + ec.message());
  const fs::path mine = d / checkpoint_file_name(ckpt.step);
  write_file_atomic(mine.string(), serialize_checkpoint(ckpt));

  // Keep this one and the newest valid earlier one; later steps (an abandoned future after a
  // resume) and invalid files go.
  bool kept_older = false;
  for (const auto& f : list_checkpoints(d)) {
    if (f.path == mine) continue;
    if (!kept_older && f.step < ckpt.step && try_load(f.path)) {
      kept_older = true;
      continue;
    }
    fs::remove(f.path, ec);
  }
}

std::optional<Checkpoint> load_newest_checkpoint(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return std::nullopt;
  for (const auto& f : list_checkpoints(dir))
    if (auto c = try_load(f.path)) return c;
  return std::nullopt;
}

}  // namespace vksph::io
