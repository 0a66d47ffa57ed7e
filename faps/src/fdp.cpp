// xfdp reader/writer (reference mpeg4-fa.md §5). Accepts Xface's files (with <source>) and the
// Standardize Me variant (no <source>).
#include "faps/fdp.h"
#include "faps/fap_table.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <pugixml.hpp>
#include <sstream>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/text_lines.h"

namespace faps {
namespace {

using th::InputError;

struct Ctx {
  const std::string& file;
  const std::string& text;
  int lineOf(const pugi::xml_node& node) const {
    // pugixml offsets are only available with parse_full offsets; we compute from the
    // node's source offset via offset_debug().
    ptrdiff_t off = node.offset_debug();
    if (off < 0) return 0;
    int line = 1;
    for (ptrdiff_t i = 0; i < off && i < static_cast<ptrdiff_t>(text.size()); ++i)
      line += text[static_cast<size_t>(i)] == '\n';
    return line;
  }
};

double attrNumber(const Ctx& c, const pugi::xml_node& node, const char* name,
                  const std::string& where, bool required = true, double fallback = 0.0) {
  pugi::xml_attribute a = node.attribute(name);
  if (!a) {
    if (required)
      throw InputError(c.file, c.lineOf(node), "missing attribute '" + std::string(name) + "'",
                       where);
    return fallback;
  }
  auto v = th::parseFiniteDouble(th::trim(a.value()));
  if (!v)
    throw InputError(
        c.file, c.lineOf(node),
        "attribute " + std::string(name) + "='" + a.value() + "' is not a finite number", where);
  return *v;
}

std::array<double, 3> attr3(const Ctx& c, const pugi::xml_node& n, const char* a, const char* b,
                            const char* d, const std::string& where) {
  return {attrNumber(c, n, a, where), attrNumber(c, n, b, where), attrNumber(c, n, d, where)};
}

InfluenceType parseType(const Ctx& c, const pugi::xml_node& n, const std::string& where) {
  std::string t = n.attribute("type").value();
  if (t == "RaisedCosInfluenceSph") return InfluenceType::Sph;
  if (t == "RaisedCosInfluenceWaveX") return InfluenceType::WaveX;
  if (t == "RaisedCosInfluenceWaveY") return InfluenceType::WaveY;
  if (t == "RaisedCosInfluenceWaveZ") return InfluenceType::WaveZ;
  throw InputError(c.file, c.lineOf(n), "unknown influence type '" + t + "'", where);
}

void appendNumber(std::string& out, double v) {
  char buf[32];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  (void)ec;
  out.append(buf, p);
}

}  // namespace

const FdpItem* Fdp::find(const std::string& name) const {
  for (const FdpItem& item : items)
    if (item.name == name) return &item;
  return nullptr;
}

std::string influenceTypeName(InfluenceType type) {
  switch (type) {
    case InfluenceType::Sph:
      return "RaisedCosInfluenceSph";
    case InfluenceType::WaveX:
      return "RaisedCosInfluenceWaveX";
    case InfluenceType::WaveY:
      return "RaisedCosInfluenceWaveY";
    case InfluenceType::WaveZ:
      return "RaisedCosInfluenceWaveZ";
  }
  return "RaisedCosInfluenceSph";
}

Fdp parseFdp(const std::string& text, const std::string& file, int vertexCount) {
  pugi::xml_document doc;
  pugi::xml_parse_result res = doc.load_buffer(text.data(), text.size(), pugi::parse_default);
  const Ctx c{file, text};
  if (!res) {
    int line = 1;
    for (ptrdiff_t i = 0; i < res.offset && i < static_cast<ptrdiff_t>(text.size()); ++i)
      line += text[static_cast<size_t>(i)] == '\n';
    throw InputError(file, line, std::string("malformed XML: ") + res.description());
  }
  pugi::xml_node root = doc.child("xfdp");
  if (!root) throw InputError(file, 0, "root element <xfdp> not found (not an Xface FDP file?)");
  Fdp fdp;
  auto heads = root.children("head");
  int headCount = static_cast<int>(std::distance(heads.begin(), heads.end()));
  if (headCount != 1)
    throw InputError(file, 0, "expected exactly one <head>, found " + std::to_string(headCount),
                     "xfdp/head");
  pugi::xml_node head = root.child("head");
  pugi::xml_node version = head.child("file");
  if (!version) throw InputError(file, c.lineOf(head), "missing <file version=...>", "head/file");
  fdp.fileVersion = version.attribute("version").value();
  if (fdp.fileVersion != "0.2")
    throw InputError(file, c.lineOf(version),
                     "unsupported FDP version '" + fdp.fileVersion + "' (need 0.2)",
                     "head/file@version");
  if (pugi::xml_node f = head.child("fapu")) {
    FdpHeaderFapu h;
    h.ES0 = attrNumber(c, f, "ES0", "head/fapu", false);
    h.IRISD0 = attrNumber(c, f, "IRISD0", "head/fapu", false);
    h.ENS0 = attrNumber(c, f, "ENS0", "head/fapu", false);
    h.MNS0 = attrNumber(c, f, "MNS0", "head/fapu", false);
    h.MW0 = attrNumber(c, f, "MW0", "head/fapu", false);
    fdp.headerFapu = h;
  }
  if (pugi::xml_node t = head.child("translation"))
    fdp.viewTranslation = attr3(c, t, "x", "y", "z", "head/translation");
  if (pugi::xml_node r = head.child("rotation")) {
    auto a = attr3(c, r, "axis_x", "axis_y", "axis_z", "head/rotation");
    fdp.viewRotation =
        std::array<double, 4>{a[0], a[1], a[2], attrNumber(c, r, "axis_angle", "head/rotation")};
  }
  if (pugi::xml_node source = root.child("source")) {
    fdp.hasSource = true;
    for (pugi::xml_node e : source.children("entity")) {
      FdpEntity ent;
      ent.alias = e.attribute("alias").value();
      ent.category = e.attribute("category").value();
      for (pugi::xml_node m : e.children("mesh"))
        ent.meshes.push_back({m.attribute("file").value(), m.attribute("format").value(),
                              m.attribute("path").value()});
      for (pugi::xml_node b : e.children("bind")) {
        FdpBind bind{b.attribute("submesh").value(), b.attribute("item").value(), std::nullopt};
        if (b.attribute("pivotX"))
          bind.pivot = attr3(c, b, "pivotX", "pivotY", "pivotZ", "source/entity/bind");
        ent.binds.push_back(bind);
      }
      fdp.source.push_back(ent);
    }
  }
  for (pugi::xml_node n : root.children("fdp")) {
    FdpItem item;
    item.name = n.attribute("name").value();
    const std::string where = "fdp[name=" + item.name + "]";
    if (item.name.empty()) throw InputError(file, c.lineOf(n), "<fdp> without a name", "fdp");
    if (!findFeaturePoint(item.name) && item.name.rfind("3.9", 0) != 0 &&
        item.name.rfind("12.", 0) != 0)
      throw InputError(file, c.lineOf(n), "'" + item.name + "' is not an MPEG-4 feature point",
                       where);
    if (fdp.find(item.name)) throw InputError(file, c.lineOf(n), "duplicate feature point", where);
    auto idx = th::parseInteger(th::trim(n.attribute("index").value()));
    if (!idx || *idx < 0 || *idx > 100000000)
      throw InputError(
          file, c.lineOf(n),
          "index '" + std::string(n.attribute("index").value()) + "' is not a vertex index",
          where + "@index");
    item.controlVertex = static_cast<int>(*idx);
    // Against the mesh first: an index past its end is that, not a zone without its vertex.
    if (vertexCount > 0 && item.controlVertex >= vertexCount)
      throw InputError(file, c.lineOf(n),
                       "control vertex " + std::to_string(item.controlVertex) +
                           " out of range for a mesh of " + std::to_string(vertexCount) +
                           " vertices",
                       where + "@index");
    item.affects = n.attribute("affects").value();
    pugi::xml_node indices = n.child("indices");
    if (indices) {
      for (std::string_view tok : th::splitTokens(indices.text().get())) {
        auto v = th::parseInteger(tok);
        if (!v || *v < 0 || *v > 100000000)
          throw InputError(file, c.lineOf(indices), "bad vertex index '" + std::string(tok) + "'",
                           where + "/indices");
        item.indices.push_back(static_cast<int>(*v));
      }
    }
    if (pugi::xml_node weights = n.child("weights")) {
      // talkinghead extension: one weight in [0, 1] per zone index, in the same order.
      for (std::string_view tok : th::splitTokens(weights.text().get())) {
        auto w = th::parseFiniteDouble(tok);
        if (!w || *w < 0 || *w > 1)
          throw InputError(file, c.lineOf(weights),
                           "bad weight '" + std::string(tok) + "' (need a number in [0, 1])",
                           where + "/weights");
        item.weights.push_back(*w);
      }
      if (item.weights.size() != item.indices.size())
        throw InputError(file, c.lineOf(weights),
                         std::to_string(item.weights.size()) + " weights for " +
                             std::to_string(item.indices.size()) + " zone indices",
                         where + "/weights");
      std::vector<std::pair<int, double>> zone;
      for (size_t k = 0; k < item.indices.size(); ++k)
        zone.push_back({item.indices[k], item.weights[k]});
      std::sort(zone.begin(), zone.end());
      for (size_t k = 0; k < zone.size(); ++k) {
        if (k > 0 && zone[k].first == zone[k - 1].first)
          throw InputError(file, c.lineOf(indices),
                           "zone index " + std::to_string(zone[k].first) +
                               " is given twice (each weighted vertex once)",
                           where + "/indices");
        item.indices[k] = zone[k].first;
        item.weights[k] = zone[k].second;
      }
      const auto control =
          std::lower_bound(item.indices.begin(), item.indices.end(), item.controlVertex);
      if (!item.influences.empty() || n.child("influence")) {
        if (control == item.indices.end() || *control != item.controlVertex ||
            item.weights[static_cast<size_t>(control - item.indices.begin())] <= 0)
          throw InputError(file, c.lineOf(weights),
                           "the control vertex " + std::to_string(item.controlVertex) +
                               " needs a weight > 0 in its own zone",
                           where + "/weights");
      }
    }
    std::sort(item.indices.begin(), item.indices.end());
    item.indices.erase(std::unique(item.indices.begin(), item.indices.end()), item.indices.end());
    for (pugi::xml_node inf : n.children("influence")) {
      Influence in;
      double fap0 = attrNumber(c, inf, "fap", where + "/influence");
      if (fap0 != std::floor(fap0) || fap0 < 0 || fap0 > 67)
        throw InputError(file, c.lineOf(inf),
                         "fap index " + std::string(inf.attribute("fap").value()) +
                             " outside 0..67 (0-based FAP index)",
                         where + "/influence@fap");
      in.fap = static_cast<int>(fap0) + 1;
      in.type = parseType(c, inf, where + "/influence@type");
      in.weight = attrNumber(c, inf, "weight", where + "/influence");
      // A raised-cosine coefficient: Xface's FDPs use -0.1..0.9; |w| > 1 moves a vertex more
      // than its feature point (1e300 tore the face with --gain xface).
      if (!(in.weight >= -1 && in.weight <= 1))
        throw InputError(
            file, c.lineOf(inf),
            "influence weight " + std::string(inf.attribute("weight").value()) + " outside -1..1",
            where + "/influence@weight");
      item.influences.push_back(in);
    }
    if (!item.influences.empty() && item.indices.empty())
      throw InputError(file, c.lineOf(n), "item has influences but an empty zone of influence",
                       where + "/indices");
    fdp.items.push_back(std::move(item));
  }
  for (pugi::xml_node r : root.children("range")) {
    FapRange range;
    const double fap0 = attrNumber(c, r, "fap", "range");
    if (fap0 != std::floor(fap0) || fap0 < 0 || fap0 > 67)
      throw InputError(file, c.lineOf(r),
                       "fap index " + std::string(r.attribute("fap").value()) +
                           " outside 0..67 (0-based FAP index)",
                       "range@fap");
    range.fap = static_cast<int>(fap0) + 1;
    const std::string where = "range[fap=" + std::string(r.attribute("fap").value()) + "]";
    // An absent bound is no bound.
    range.min = attrNumber(c, r, "min", where, false, -std::numeric_limits<double>::infinity());
    range.max = attrNumber(c, r, "max", where, false, std::numeric_limits<double>::infinity());
    if (!(range.min <= 0 && range.max >= 0))
      throw InputError(file, c.lineOf(r), "a range of motion must contain 0 (min <= 0 <= max)",
                       where);
    for (const FapRange& other : fdp.ranges)
      if (other.fap == range.fap)
        throw InputError(file, c.lineOf(r), "a second range for this FAP", where);
    fdp.ranges.push_back(range);
  }
  if (vertexCount > 0) validateFdpIndices(fdp, vertexCount, file);
  return fdp;
}

void validateFdpIndices(const Fdp& fdp, int vertexCount, const std::string& file) {
  for (const FdpItem& item : fdp.items) {
    const std::string where = "fdp[name=" + item.name + "]";
    if (item.controlVertex < 0 || item.controlVertex >= vertexCount)
      throw InputError(file, 0,
                       "control vertex " + std::to_string(item.controlVertex) +
                           " out of range for a mesh of " + std::to_string(vertexCount) +
                           " vertices",
                       where + "@index");
    for (int v : item.indices)
      if (v < 0 || v >= vertexCount)
        throw InputError(file, 0,
                         "zone index " + std::to_string(v) + " out of range for a mesh of " +
                             std::to_string(vertexCount) + " vertices",
                         where + "/indices");
  }
}

Fdp readFdp(const std::filesystem::path& path, int vertexCount) {
  return parseFdp(th::readWholeFile(path), path.string(), vertexCount);
}

std::string formatFdp(const Fdp& fdp) {
  std::string o = "<?xml version=\"1.0\"?>\n<xfdp>\n\t<head>\n";
  o += "\t\t<file version=\"" + fdp.fileVersion + "\" />\n";
  auto num = [&](const char* name, double v) {
    o += ' ';
    o += name;
    o += "=\"";
    appendNumber(o, v);
    o += '"';
  };
  if (fdp.headerFapu) {
    o += "\t\t<fapu";
    num("ENS0", fdp.headerFapu->ENS0);
    num("ES0", fdp.headerFapu->ES0);
    num("IRISD0", fdp.headerFapu->IRISD0);
    num("MNS0", fdp.headerFapu->MNS0);
    num("MW0", fdp.headerFapu->MW0);
    o += " />\n";
  }
  if (fdp.viewTranslation) {
    o += "\t\t<translation";
    num("x", (*fdp.viewTranslation)[0]);
    num("y", (*fdp.viewTranslation)[1]);
    num("z", (*fdp.viewTranslation)[2]);
    o += " />\n";
  }
  if (fdp.viewRotation) {
    o += "\t\t<rotation";
    num("axis_angle", (*fdp.viewRotation)[3]);
    num("axis_x", (*fdp.viewRotation)[0]);
    num("axis_y", (*fdp.viewRotation)[1]);
    num("axis_z", (*fdp.viewRotation)[2]);
    o += " />\n";
  }
  o += "\t</head>\n";
  auto esc = [](const std::string& s) {
    std::string r;
    for (char ch : s) {
      switch (ch) {
        case '&':
          r += "&amp;";
          break;
        case '<':
          r += "&lt;";
          break;
        case '>':
          r += "&gt;";
          break;
        case '"':
          r += "&quot;";
          break;
        default:
          r += ch;
      }
    }
    return r;
  };
  if (fdp.hasSource) {
    o += "\t<source>\n";
    for (const FdpEntity& e : fdp.source) {
      o += "\t\t<entity alias=\"" + esc(e.alias) + "\" category=\"" + esc(e.category) + "\">\n";
      for (const FdpMeshRef& m : e.meshes) {
        o += "\t\t\t<mesh file=\"" + esc(m.file) + "\" format=\"" + esc(m.format) + "\"";
        if (!m.path.empty()) o += " path=\"" + esc(m.path) + "\"";
        o += " />\n";
      }
      for (const FdpBind& b : e.binds) {
        o += "\t\t\t<bind submesh=\"" + esc(b.submesh) + "\" item=\"" + esc(b.item) + "\"";
        if (b.pivot) {
          num("pivotX", (*b.pivot)[0]);
          num("pivotY", (*b.pivot)[1]);
          num("pivotZ", (*b.pivot)[2]);
        }
        o += " />\n";
      }
      o += "\t\t</entity>\n";
    }
    o += "\t</source>\n";
  }
  for (const FdpItem& item : fdp.items) {
    o += "\t<fdp affects=\"" + esc(item.affects) + "\" index=\"" +
         std::to_string(item.controlVertex) + "\" name=\"" + esc(item.name) + "\">\n\t\t<indices>";
    for (int v : item.indices) o += std::to_string(v) + " ";
    o += "</indices>\n";
    if (!item.weights.empty()) {
      o += "\t\t<weights>";
      for (double w : item.weights) {
        appendNumber(o, w);
        o += ' ';
      }
      o += "</weights>\n";
    }
    for (const Influence& in : item.influences) {
      o += "\t\t<influence fap=\"" + std::to_string(in.fap - 1) + "\" type=\"" +
           influenceTypeName(in.type) + "\"";
      num("weight", in.weight);
      o += " />\n";
    }
    o += "\t</fdp>\n";
  }
  for (const FapRange& r : fdp.ranges) {
    o += "\t<range fap=\"" + std::to_string(r.fap - 1) + "\"";
    if (std::isfinite(r.min)) num("min", r.min);
    if (std::isfinite(r.max)) num("max", r.max);
    o += " />\n";
  }
  o += "</xfdp>\n";
  return o;
}

void writeFdp(const std::filesystem::path& path, const Fdp& fdp) {
  th::writeFileAtomically(path, formatFdp(fdp));
}

}  // namespace faps
