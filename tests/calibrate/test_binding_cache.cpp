// The on-disk binding cache (calibrate/binding_cache.h): round trip, and every way a file can be
// stale or broken is detected (the caller rebuilds).
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <limits>

#include "calibrate/binding_cache.h"
#include "test_support.h"

namespace {
using namespace calibrate;

GenericBinding sample() {
  GenericBinding b;
  b.cage.V = th::MatX3d::Random(10, 3);
  b.cage.F.resize(4, 3);
  b.cage.F << 0, 1, 2, 2, 3, 4, 5, 6, 7, 7, 8, 9;
  b.cage.scale = 1.41;
  b.cage.offset = 0.125;
  b.cage.rayMisses = 3;
  b.cage.earVertices = 7;
  b.H = RowMatrix::Random(20, 10).cwiseAbs();
  return b;
}

std::string readAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void writeAll(const std::filesystem::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << s;
}

TEST(BindingCache, RoundTrip) {
  const auto dir = th::test::freshTempDir("binding_cache_rt");
  const GenericBinding b = sample();
  writeBindingCache(dir / "c.bin", 42, b);
  std::string why;
  const auto r = readBindingCache(dir / "c.bin", 42, &why);
  ASSERT_TRUE(r) << why;
  EXPECT_EQ(r->cage.V, b.cage.V);
  EXPECT_EQ(r->cage.F, b.cage.F);
  EXPECT_DOUBLE_EQ(r->cage.scale, 1.41);
  EXPECT_DOUBLE_EQ(r->cage.offset, 0.125);
  EXPECT_EQ(r->cage.rayMisses, 3);
  EXPECT_EQ(r->cage.earVertices, 7);
  EXPECT_LT((r->H - b.H).cwiseAbs().maxCoeff(), 1e-7);  // stored as float32
}

TEST(BindingCache, StaleOrBrokenFilesAreRejected) {
  const auto dir = th::test::freshTempDir("binding_cache_bad");
  const auto path = dir / "c.bin";
  writeBindingCache(path, 42, sample());
  const std::string good = readAll(path);
  std::string why;
  EXPECT_FALSE(readBindingCache(dir / "missing.bin", 42, &why));
  EXPECT_FALSE(readBindingCache(path, 43, &why));
  EXPECT_NE(why.find("another"), std::string::npos) << why;

  writeAll(path, good.substr(0, good.size() / 2));
  EXPECT_FALSE(readBindingCache(path, 42, &why));
  EXPECT_NE(why.find("truncated"), std::string::npos) << why;

  writeAll(path, good.substr(0, 10));
  EXPECT_FALSE(readBindingCache(path, 42, &why));

  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x40;
  writeAll(path, flipped);
  EXPECT_FALSE(readBindingCache(path, 42, &why));
  EXPECT_NE(why.find("checksum"), std::string::npos) << why;

  std::string version = good;
  version[8] = static_cast<char>(kBindingCacheVersion + 1);  // first byte of the version field
  writeAll(path, version);
  EXPECT_FALSE(readBindingCache(path, 42, &why));
  EXPECT_NE(why.find("version"), std::string::npos) << why;

  writeAll(path, "not a cache at all, just text");
  EXPECT_FALSE(readBindingCache(path, 42, &why));

  writeAll(path, good);
  EXPECT_TRUE(readBindingCache(path, 42, &why)) << why;
}

// A cache file around `payload` whose header and checksum are valid, so that only the payload's
// own checks stand between it and the caller.
template <class T>
void append(std::string& s, const T& v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}
void writeChecksummed(const std::filesystem::path& path, std::uint64_t key,
                      const std::string& payload) {
  std::string file = "THHCACHE";
  append(file, kBindingCacheVersion);
  append(file, key);
  append(file, static_cast<std::uint64_t>(payload.size()));
  file += payload;
  append(file, hashBytes(payload.data(), payload.size()));
  writeAll(path, file);
}
std::string payloadOf(const GenericBinding& b, std::int64_t hRows, std::int64_t hCols, float fill) {
  std::string s;
  for (std::int64_t d :
       {std::int64_t{b.cage.V.rows()}, std::int64_t{b.cage.F.rows()}, hRows, hCols})
    append(s, d);
  s.append(reinterpret_cast<const char*>(b.cage.V.data()), sizeof(double) * b.cage.V.size());
  s.append(reinterpret_cast<const char*>(b.cage.F.data()), sizeof(int) * b.cage.F.size());
  if (hRows * hCols < 1000000)
    for (std::int64_t i = 0; i < hRows * hCols; ++i) append(s, fill);
  append(s, b.cage.scale);
  append(s, b.cage.offset);
  for (int i = 0; i < 6; ++i) append(s, std::int32_t{0});
  return s;
}

TEST(BindingCache, PayloadsWithAValidChecksumAreStillChecked) {
  const auto dir = th::test::freshTempDir("binding_cache_payload");
  const auto path = dir / "c.bin";
  const GenericBinding b = sample();
  std::string why;
  // The layout this test writes is the reader's: with sane contents it loads.
  writeChecksummed(path, 42, payloadOf(b, 20, 10, 0.1f));
  ASSERT_TRUE(readBindingCache(path, 42, &why)) << why;

  // Dimensions that would need 2⁶² weights: rejected before any allocation.
  writeChecksummed(path, 42, payloadOf(b, std::int64_t{1} << 31, std::int64_t{1} << 31, 0));
  EXPECT_FALSE(readBindingCache(path, 42, &why));
  EXPECT_NE(why.find("size does not match"), std::string::npos) << why;

  // H with a column per vertex of some other cage.
  writeChecksummed(path, 42, payloadOf(b, 10, 20, 0.1f));
  EXPECT_FALSE(readBindingCache(path, 42, &why));
  EXPECT_NE(why.find("cage's vertex count"), std::string::npos) << why;

  // Non-finite weights.
  writeChecksummed(path, 42, payloadOf(b, 20, 10, std::numeric_limits<float>::quiet_NaN()));
  EXPECT_FALSE(readBindingCache(path, 42, &why));
  EXPECT_NE(why.find("non-finite"), std::string::npos) << why;
}

TEST(BindingCache, KeyDependsOnEveryInput) {
  th::Mesh m;
  m.V = th::MatX3d::Random(5, 3);
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  Landmarks l;
  l.points.resize(2);
  CageTopology t;
  t.F = m.F;
  const std::uint64_t k = bindingKey(m, l, t, {}, {});
  EXPECT_EQ(k, bindingKey(m, l, t, {}, {}));
  th::Mesh m2 = m;
  m2.V(2, 1) += 1e-9;
  EXPECT_NE(k, bindingKey(m2, l, t, {}, {}));
  Landmarks l2 = l;
  l2.points[1].position.x() = 1;
  EXPECT_NE(k, bindingKey(m, l2, t, {}, {}));
  HarmonicOptions h;
  h.resolution += 1;
  EXPECT_NE(k, bindingKey(m, l, t, {}, h));
  // The method and the boundary method's flux refinement are part of the key: a cache written
  // by one method is never read as the other's.
  HarmonicOptions grid, boundary, refined;
  grid.method = calibrate::HarmonicMethod::Grid;
  boundary.method = calibrate::HarmonicMethod::Boundary;
  refined.method = calibrate::HarmonicMethod::Boundary;
  refined.fluxSubdivisions = 1;
  EXPECT_NE(bindingKey(m, l, t, {}, grid), bindingKey(m, l, t, {}, boundary));
  EXPECT_NE(bindingKey(m, l, t, {}, boundary), bindingKey(m, l, t, {}, refined));
  // The grid's near-cage band changes its weights, so it is in the key; the boundary method
  // does not use it, so there it is not (one cache for any band).
  HarmonicOptions plainGrid = grid, otherBoundary = boundary;
  plainGrid.boundaryBand = 0;
  otherBoundary.boundaryBand = 0;
  EXPECT_NE(bindingKey(m, l, t, {}, grid), bindingKey(m, l, t, {}, plainGrid));
  EXPECT_EQ(bindingKey(m, l, t, {}, boundary), bindingKey(m, l, t, {}, otherBoundary));
  CageOptions c;
  c.earWeight = 0.6;
  EXPECT_NE(k, bindingKey(m, l, t, c, {}));
}

// Issue 22, defect 22b: the payload reader passed an empty matrix's null data() to memcpy
// (UBSan at binding_cache.cpp:36 under the fuzzer); an empty cage and H round-trip exactly.
TEST(BindingCache, EmptyMatricesRoundTripWithoutTouchingNullData) {
  const auto dir = th::test::freshTempDir("binding_cache_empty");
  GenericBinding b;
  b.cage.V.resize(0, 3);
  b.cage.F.resize(0, 3);
  b.H.resize(0, 0);
  b.cage.scale = 2.5;
  writeBindingCache(dir / "e.bin", 7, b);
  std::string why;
  const auto r = readBindingCache(dir / "e.bin", 7, &why);
  ASSERT_TRUE(r) << why;
  EXPECT_EQ(r->cage.V.rows(), 0);
  EXPECT_EQ(r->H.size(), 0);
  EXPECT_DOUBLE_EQ(r->cage.scale, 2.5);
  // A directory where the cache file should be is "not a file", never read.
  std::filesystem::create_directories(dir / "d.bin");
  EXPECT_FALSE(readBindingCache(dir / "d.bin", 7, &why));
  EXPECT_EQ(why, "cache entry is not a file");
}

}  // namespace
