#include "calibrate/binding_cache.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <vector>

#include "common/atomic_file.h"

namespace calibrate {
namespace {
constexpr char kMagic[8] = {'T', 'H', 'H', 'C', 'A', 'C', 'H', 'E'};

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    bytes(&v, sizeof v);
  }
  void bytes(const void* p, size_t n) {
    const auto* c = static_cast<const char*>(p);
    buf.insert(buf.end(), c, c + n);
  }
  std::vector<char> buf;
};

class Reader {
 public:
  Reader(const char* p, size_t n) : m_p(p), m_n(n) {}
  template <class T>
  bool get(T& v) {
    return bytes(&v, sizeof v);
  }
  bool bytes(void* out, size_t n) {
    if (n > m_n - m_off) return false;
    if (n == 0) return true;  // an empty matrix's data() may be null: no memcpy (UBSan)
    std::memcpy(out, m_p + m_off, n);
    m_off += n;
    return true;
  }
  size_t remaining() const { return m_n - m_off; }

 private:
  const char* m_p;
  size_t m_n, m_off = 0;
};
}  // namespace

std::uint64_t hashBytes(const void* data, size_t n, std::uint64_t seed) {
  // FNV-1a over 8-byte words with a final avalanche (splitmix64); fast enough for ~50 MB.
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = seed ^ (n * 0x100000001B3ull);
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = (h ^ w) * 0x100000001B3ull;
    h ^= h >> 29;
  }
  for (; i < n; ++i) h = (h ^ p[i]) * 0x100000001B3ull;
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 31;
  return h;
}

std::uint64_t bindingKey(const th::Mesh& generic, const Landmarks& landmarks,
                         const CageTopology& topology, const CageOptions& c,
                         const HarmonicOptions& hopt) {
  std::uint64_t h = hashBytes(&kBindingCacheVersion, sizeof kBindingCacheVersion);
  h = hashBytes(generic.V.data(), sizeof(double) * static_cast<size_t>(generic.V.size()), h);
  h = hashBytes(generic.F.data(), sizeof(int) * static_cast<size_t>(generic.F.size()), h);
  const th::MatX3d L = landmarks.positions();
  h = hashBytes(L.data(), sizeof(double) * static_cast<size_t>(L.size()), h);
  h = hashBytes(topology.F.data(), sizeof(int) * static_cast<size_t>(topology.F.size()), h);
  const double cageParams[] = {double(c.subdivisionLevels),
                               c.firstScale,
                               c.scaleStep,
                               double(c.maxScaleSteps),
                               c.earWeight,
                               double(c.offsetBisections),
                               c.minOffsetFraction,
                               double(c.foldRepairIterations)};
  h = hashBytes(cageParams, sizeof cageParams, h);
  const int hp[] = {static_cast<int>(hopt.method), hopt.resolution, hopt.padding,
                    hopt.fluxSubdivisions};
  h = hashBytes(hp, sizeof hp, h);
  // The near-cage correction changes the grid's weights; the boundary method ignores it.
  const double band = hopt.method == HarmonicMethod::Grid ? hopt.boundaryBand : 0.0;
  return hashBytes(&band, sizeof band, h);
}

void writeBindingCache(const std::filesystem::path& path, std::uint64_t key,
                       const GenericBinding& b) {
  Writer payload;
  const std::int64_t dims[4] = {b.cage.V.rows(), b.cage.F.rows(), b.H.rows(), b.H.cols()};
  payload.bytes(dims, sizeof dims);
  payload.bytes(b.cage.V.data(), sizeof(double) * static_cast<size_t>(b.cage.V.size()));
  payload.bytes(b.cage.F.data(), sizeof(int) * static_cast<size_t>(b.cage.F.size()));
  // H as float32: half the file (I/O dominates a warm fit); the rounding is ~1e-7 relative.
  const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Hf =
      b.H.cast<float>();
  payload.bytes(Hf.data(), sizeof(float) * static_cast<size_t>(Hf.size()));
  payload.put(b.cage.scale);
  payload.put(b.cage.offset);
  const std::int32_t counters[6] = {b.cage.rayMisses,      b.cage.missesRecovered,
                                    b.cage.earVertices,    b.cage.foldedTriangles,
                                    b.cage.foldsRemaining, b.cage.baseFoldedTriangles};
  payload.bytes(counters, sizeof counters);
  const std::uint64_t checksum = hashBytes(payload.buf.data(), payload.buf.size());
  std::filesystem::create_directories(path.parent_path().empty() ? "." : path.parent_path());
  th::writeFileAtomically(path, [&](std::ostream& out) {
    Writer head;
    head.bytes(kMagic, sizeof kMagic);
    head.put(kBindingCacheVersion);
    head.put(key);
    head.put(static_cast<std::uint64_t>(payload.buf.size()));
    out.write(head.buf.data(), static_cast<std::streamsize>(head.buf.size()));
    out.write(payload.buf.data(), static_cast<std::streamsize>(payload.buf.size()));
    out.write(reinterpret_cast<const char*>(&checksum), sizeof checksum);
  });
}

std::optional<GenericBinding> readBindingCache(const std::filesystem::path& path, std::uint64_t key,
                                               std::string* whyNot) {
  auto fail = [&](const std::string& why) -> std::optional<GenericBinding> {
    if (whyNot) *whyNot = why;
    return std::nullopt;
  };
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return fail("no cache file");
  if (!std::filesystem::is_regular_file(path, ec)) return fail("cache entry is not a file");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return fail("cannot open the cache file");
  const std::streamoff fileSize = in.tellg();
  in.seekg(0);
  // The header first: a stale cache is rejected without reading its payload.
  char header[sizeof kMagic + sizeof(std::uint32_t) + 2 * sizeof(std::uint64_t)];
  if (fileSize < static_cast<std::streamoff>(sizeof header) || !in.read(header, sizeof header))
    return fail("cache file is truncated");
  Reader r(header, sizeof header);
  char magic[8];
  std::uint32_t version = 0;
  std::uint64_t fileKey = 0, size = 0, checksum = 0;
  if (!r.bytes(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof magic) != 0)
    return fail("not a talkinghead binding cache");
  if (!r.get(version) || version != kBindingCacheVersion)
    return fail("cache format version " + std::to_string(version) + " (expected " +
                std::to_string(kBindingCacheVersion) + ")");
  if (!r.get(fileKey) || fileKey != key)
    return fail("cache is for another generic, cage or solver setting");
  if (!r.get(size) ||
      static_cast<std::uint64_t>(fileSize) != sizeof header + size + sizeof checksum)
    return fail("cache file is truncated or has trailing data");
  std::vector<char> data(static_cast<size_t>(size + sizeof checksum));
  if (!in.read(data.data(), static_cast<std::streamsize>(data.size())))
    return fail("cannot read the cache file");
  const char* payloadStart = data.data();
  std::memcpy(&checksum, payloadStart + size, sizeof checksum);
  if (hashBytes(payloadStart, size) != checksum)
    return fail("cache checksum mismatch (corrupt file)");
  Reader p(payloadStart, size);
  std::int64_t dims[4];
  if (!p.bytes(dims, sizeof dims)) return fail("cache payload too short");
  for (std::int64_t d : dims)
    if (d < 0 || d > (1ll << 31)) return fail("cache dimensions out of range");
  // The sizes are checked against the payload before anything is allocated: a file whose
  // checksum holds can still claim a 2³¹ × 2³¹ H. With every dimension ≤ 2³¹ none of these
  // products overflows 64 bits, and H's bytes are formed only once its cells fit the payload.
  const auto u = [](std::int64_t d) { return static_cast<std::uint64_t>(d); };
  const std::uint64_t left = p.remaining();
  const std::uint64_t fixedBytes = sizeof(double) * 3 * u(dims[0]) + sizeof(int) * 3 * u(dims[1]) +
                                   2 * sizeof(double) + 6 * sizeof(std::int32_t);
  const std::uint64_t weights = u(dims[2]) * u(dims[3]);
  if (fixedBytes > left || weights > (left - fixedBytes) / sizeof(float) ||
      fixedBytes + sizeof(float) * weights != left)
    return fail("cache payload size does not match its dimensions");
  if (dims[3] != dims[0]) return fail("cache weights do not match its cage's vertex count");
  GenericBinding b;
  b.cage.V.resize(dims[0], 3);
  b.cage.F.resize(dims[1], 3);
  b.H.resize(dims[2], dims[3]);
  p.bytes(b.cage.V.data(), sizeof(double) * static_cast<size_t>(b.cage.V.size()));
  p.bytes(b.cage.F.data(), sizeof(int) * static_cast<size_t>(b.cage.F.size()));
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Hf(b.H.rows(), b.H.cols());
  p.bytes(Hf.data(), sizeof(float) * static_cast<size_t>(Hf.size()));
  b.H = Hf.cast<double>();
  p.get(b.cage.scale);
  p.get(b.cage.offset);
  std::int32_t c[6];
  p.bytes(c, sizeof c);
  b.cage.rayMisses = c[0], b.cage.missesRecovered = c[1], b.cage.earVertices = c[2];
  b.cage.foldedTriangles = c[3], b.cage.foldsRemaining = c[4], b.cage.baseFoldedTriangles = c[5];
  for (Eigen::Index i = 0; i < b.cage.F.size(); ++i)
    if (b.cage.F.data()[i] < 0 || b.cage.F.data()[i] >= b.cage.V.rows())
      return fail("cache cage face index out of range");
  if (!b.cage.V.allFinite() || !b.H.allFinite() || !std::isfinite(b.cage.scale) ||
      !std::isfinite(b.cage.offset))
    return fail("cache holds non-finite values");
  return b;
}

}  // namespace calibrate
