#pragma once
// Facial Definition Parameters in Xface's XML form ("xfdp", reference mpeg4-fa.md §5):
// feature points with their zones of influence and deformation rules.
//
// Indices are 0-based vertex indices into the mesh named by `affects` (the OBJ `v` order).
// `Influence::fap` is the 1-based FAP number; the XML's `fap` attribute is the 0-based index
// (FAP number − 1), converted on read and write.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace faps {

enum class InfluenceType { Sph, WaveX, WaveY, WaveZ };

struct Influence {
  int fap = 0;  // 1..68
  InfluenceType type = InfluenceType::Sph;
  double weight = 0.0;  // raised-cosine coefficient; may be negative or 0 (disabled)
  bool operator==(const Influence&) const = default;
};

struct FdpItem {
  std::string name;          // feature point, e.g. "2.1"
  int controlVertex = -1;    // `index`: the vertex the FP sits on
  std::string affects;       // mesh name
  std::vector<int> indices;  // zone of influence (sorted, unique)
  std::vector<Influence> influences;
  // Optional per-vertex weight profile (talkinghead extension, `<weights>` after `<indices>`):
  // empty, or one value in [0, 1] per entry of `indices`, in the same order. When present it
  // replaces the raised cosine's shape (1 + cos(π·d/dmax))/2, so a zone can fade smoothly
  // into its neighbours (see face_rig.h). Xface files never carry it.
  std::vector<double> weights;
  bool operator==(const FdpItem&) const = default;
};

// The raw reference distances stored in the header (model units, not divided by 1024).
// Reported only: talkinghead measures FAPU on the face itself (see fapu.h).
struct FdpHeaderFapu {
  double ES0 = 0, IRISD0 = 0, ENS0 = 0, MNS0 = 0, MW0 = 0;
  bool operator==(const FdpHeaderFapu&) const = default;
};

struct FdpMeshRef {
  std::string file, format, path;
  bool operator==(const FdpMeshRef&) const = default;
};
struct FdpBind {
  std::string submesh, item;  // item: Hair, LeftEye, RightEye, LowerTeeth, UpperTeeth, Tongue, None
  std::optional<std::array<double, 3>> pivot;
  bool operator==(const FdpBind&) const = default;
};
struct FdpEntity {
  std::string alias, category;
  std::vector<FdpMeshRef> meshes;
  std::vector<FdpBind> binds;
  bool operator==(const FdpEntity&) const = default;
};

// A FAP's range of motion (talkinghead extension, `<range fap=".." min=".." max=".." />` under
// <xfdp>, fap 0-based like <influence>): the rig clamps that FAP's value to [min, max] FAPU
// counts before deforming, where a larger value would fold the face's skin (zone_builder.h).
// A bound the file leaves out is ±infinity.
struct FapRange {
  int fap = 0;              // 1..68
  double min = 0, max = 0;  // min <= 0 <= max
  bool operator==(const FapRange&) const = default;
};

struct Fdp {
  std::string fileVersion = "0.2";
  std::optional<FdpHeaderFapu> headerFapu;
  std::optional<std::array<double, 3>> viewTranslation;  // XfaceEd camera; not geometry
  std::optional<std::array<double, 4>> viewRotation;     // axis x,y,z + angle (rad)
  bool hasSource = false;                                // Standardize Me files have none
  std::vector<FdpEntity> source;
  std::vector<FdpItem> items;
  std::vector<FapRange> ranges;  // empty in Xface files
  bool operator==(const Fdp&) const = default;

  const FdpItem* find(const std::string& name) const;
};

// Reads an xfdp file. Errors name the file, the element (e.g. `fdp[name=2.1]/indices`) and,
// where pugixml reports it, the line. vertexCount > 0 validates every index against the mesh.
Fdp readFdp(const std::filesystem::path& path, int vertexCount = 0);
Fdp parseFdp(const std::string& text, const std::string& name, int vertexCount = 0);

// Throws InputError naming the item if any index is outside [0, vertexCount).
void validateFdpIndices(const Fdp& fdp, int vertexCount, const std::string& name);

// Writes the xfdp (written atomically by writeFdp). parseFdp(formatFdp(f)) == f.
std::string formatFdp(const Fdp& fdp);
void writeFdp(const std::filesystem::path& path, const Fdp& fdp);

std::string influenceTypeName(InfluenceType type);  // "RaisedCosInfluenceSph", ...

}  // namespace faps
