#pragma once
// On-disk cache of a generic's binding: its cage and the harmonic coordinates H of its vertices
// (harmonic.h), which depend only on the generic, so they are computed once per generic.
//
// Binary layout (little-endian):
//   "THHCACHE" | u32 format version | u64 key | u64 payload bytes | payload | u64 checksum
//   payload: i64 #cageV, #cageF, #rows(H), #cols(H); cage V (f64), cage F (i32), H (f32,
//   row-major; ~1e-7 relative rounding); then f64 scale, offset and i32 counters of the cage build.
// The key hashes everything the binding depends on (generic mesh, landmarks, topology, cage and
// solver options, format version); the checksum covers the payload. A file with another magic,
// version, key, size or checksum is reported and ignored (the caller rebuilds); writes are atomic.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "calibrate/cage.h"
#include "calibrate/harmonic.h"

namespace calibrate {

// 3: harmonic method in the key; 4: grid near-cage correction (boundaryBand, in the key), METIS
constexpr std::uint32_t kBindingCacheVersion = 4;

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct GenericBinding {
  Cage cage;    // V, F, scale, offset and counters (notes and base are not stored)
  RowMatrix H;  // #generic vertices × #cage vertices
};

// 64-bit hash of raw bytes, chainable through `seed`.
std::uint64_t hashBytes(const void* data, size_t bytes, std::uint64_t seed = 0x9E3779B97F4A7C15ull);

std::uint64_t bindingKey(const th::Mesh& generic, const Landmarks& landmarks,
                         const CageTopology& topology, const CageOptions& cage,
                         const HarmonicOptions& harmonic);

void writeBindingCache(const std::filesystem::path& path, std::uint64_t key,
                       const GenericBinding& binding);

// nullopt (with the reason in *whyNot) when absent, truncated, corrupt, from another version or
// for another key.
std::optional<GenericBinding> readBindingCache(const std::filesystem::path& path, std::uint64_t key,
                                               std::string* whyNot = nullptr);

}  // namespace calibrate
