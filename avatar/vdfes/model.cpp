#include "avatar/vdfes/model.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#include "common/file_read.hpp"
#include "common/json_reader.hpp"

namespace toonface::vdfes {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the model file is little-endian, and so is every target toonface builds for");

constexpr std::string_view kFormat = "toonface-vdfes-model";

void put_u32(std::string& out, std::uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);
  out.append(b, 4);
}

template <typename T>
void put_array(std::string& out, const T* data, std::size_t count) {
  if (count > 0) out.append(reinterpret_cast<const char*>(data), count * sizeof(T));
}

// Reads the arrays in order, each bounds-checked against what is left.
class ArrayReader {
 public:
  ArrayReader(std::string_view bytes, std::string origin)
      : bytes_(bytes), origin_(std::move(origin)) {}
  template <typename T>
  std::vector<T> take(std::size_t count, const std::string& what) {
    if (count > (bytes_.size() - at_) / sizeof(T))
      json_reader::fail(origin_ + ": truncated: " + what + " needs " +
                        std::to_string(count * sizeof(T)) + " bytes, " +
                        std::to_string(bytes_.size() - at_) + " left");
    std::vector<T> out(count);
    if (count > 0) std::memcpy(out.data(), bytes_.data() + at_, count * sizeof(T));
    at_ += count * sizeof(T);
    return out;
  }
  std::size_t left() const { return bytes_.size() - at_; }

 private:
  std::string_view bytes_;
  std::string origin_;
  std::size_t at_ = 0;
};

int count_of(const nlohmann::json& j, const char* key, const std::string& where, long max) {
  const double v = json_reader::number(json_reader::field(j, key, where), where + "." + key);
  if (v < 0 || v > static_cast<double>(max) || v != std::floor(v))
    json_reader::fail(where + "." + key + ": must be a whole number 0.." + std::to_string(max));
  return static_cast<int>(v);
}

}  // namespace

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string fnv1a64_hex(std::string_view bytes) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(fnv1a64(bytes)));
  return b;
}

int Model::action_index(std::string_view name) const {
  for (std::size_t i = 0; i < actions.size(); ++i)
    if (actions[i].name == name) return static_cast<int>(i);
  return -1;
}

std::string serialize_model(const Model& model) {
  nlohmann::ordered_json h;
  h["format"] = kFormat;
  h["version"] = kModelVersion;
  h["character"] = model.character;
  h["grid"] = {{"latitudes_deg", model.latitudes_deg}, {"longitudes_deg", model.longitudes_deg}};
  h["vertices"] = model.vertex_count;
  for (const ModelComponent& c : model.components)
    h["components"].push_back({{"name", c.name},
                               {"parent", c.parent},
                               {"colour", c.colour},
                               {"closed", c.closed},
                               {"contours", c.contours},
                               {"gaze", c.gaze},
                               {"first_vertex", c.first_vertex},
                               {"vertex_count", c.vertex_count},
                               {"triangles", c.triangles.size()},
                               {"boundary", c.boundary.size()}});
  h["actions"] = nlohmann::ordered_json::array();
  for (const ModelAction& a : model.actions)
    h["actions"].push_back(
        {{"name", a.name}, {"components", a.components}, {"vertices", a.vertices.size()}});
  h["provenance"] = nlohmann::ordered_json::array();  // in the order given
  for (const auto& [file, hash] : model.provenance) h["provenance"].push_back({file, hash});
  std::string header = h.dump();
  header.append((4 - header.size() % 4) % 4, ' ');  // the arrays 4-byte aligned

  std::string out(kModelMagic);
  put_u32(out, kModelVersion);
  put_u32(out, static_cast<std::uint32_t>(header.size()));
  out += header;
  for (const ModelComponent& c : model.components) {
    // std::array<int, 3> is three contiguous ints.
    put_array(out, reinterpret_cast<const int*>(c.triangles.data()), c.triangles.size() * 3);
    put_array(out, c.boundary.data(), c.boundary.size());
  }
  for (const auto& key : model.keys) put_array(out, key.data(), key.size());
  for (const ModelAction& a : model.actions) {
    put_array(out, a.vertices.data(), a.vertices.size());
    for (const auto& o : a.offsets) put_array(out, o.data(), o.size());
  }
  const std::uint64_t sum = fnv1a64(out);
  char b[8];
  std::memcpy(b, &sum, 8);
  out.append(b, 8);
  return out;
}

Result<Model> parse_model(std::string_view bytes, const std::string& origin) {
  if (bytes.size() < kModelMagic.size() + 16)
    return Error{origin + ": truncated: " + std::to_string(bytes.size()) + " bytes"};
  if (bytes.substr(0, kModelMagic.size()) != kModelMagic)
    return Error{origin + ": not a VDFES model file (no TFVDFES magic)"};
  std::uint32_t version = 0, header_bytes = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&header_bytes, bytes.data() + 12, 4);
  if (version != kModelVersion)
    return Error{origin + ": model format version " + std::to_string(version) + ", expected " +
                 std::to_string(kModelVersion) + " (rebuild it with toonface vdfes build)"};
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  if (fnv1a64(bytes.substr(0, bytes.size() - 8)) != stored)
    return Error{origin + ": checksum mismatch (a truncated or edited file)"};
  if (header_bytes > bytes.size() - 24)
    return Error{origin + ": truncated: the header claims " + std::to_string(header_bytes) +
                 " bytes"};
  const std::string_view header = bytes.substr(16, header_bytes);
  const std::string_view body = bytes.substr(16 + header_bytes, bytes.size() - 24 - header_bytes);
  return json_reader::run_reading(origin, [&]() -> Model {
    using json_reader::fail;
    using json_reader::field;
    const nlohmann::json h = nlohmann::json::parse(header, nullptr, false);
    if (h.is_discarded()) fail(origin + ": the header is not JSON");
    json_reader::check_keys(h,
                            {"format", "version", "character", "grid", "vertices", "components",
                             "actions", "provenance"},
                            origin);
    const auto& format = field(h, "format", origin);
    if (!format.is_string() || format.get<std::string>() != kFormat)
      fail(origin + ": not a " + std::string(kFormat));
    Model m;
    const auto& name = field(h, "character", origin);
    if (!name.is_string()) fail(origin + ": character: expected a string");
    m.character = name.get<std::string>();
    const auto& grid = field(h, "grid", origin);
    json_reader::check_keys(grid, {"latitudes_deg", "longitudes_deg"}, origin + ": grid");
    for (const char* axis : {"latitudes_deg", "longitudes_deg"}) {
      const auto& a = field(grid, axis, origin + ": grid");
      if (!a.is_array() || a.empty() || a.size() > 64)
        fail(origin + ": grid." + axis + ": expected 1..64 angles");
      auto& out = std::string(axis) == "latitudes_deg" ? m.latitudes_deg : m.longitudes_deg;
      for (const auto& v : a) out.push_back(json_reader::number(v, origin + ": grid." + axis));
      for (std::size_t i = 1; i < out.size(); ++i)
        if (!(out[i] > out[i - 1])) fail(origin + ": grid." + axis + ": not ascending");
    }
    constexpr long kMaxVertices = 1 << 20;
    m.vertex_count = count_of(h, "vertices", origin, kMaxVertices);
    const auto& comps = field(h, "components", origin);
    if (!comps.is_array() || comps.empty() || comps.size() > 256)
      fail(origin + ": components: expected 1..256");
    int next_vertex = 0;
    for (const auto& c : comps) {
      const std::string where = origin + ": component " + std::to_string(m.components.size());
      json_reader::check_keys(c,
                              {"name", "parent", "colour", "closed", "contours", "gaze",
                               "first_vertex", "vertex_count", "triangles", "boundary"},
                              where);
      ModelComponent mc;
      if (!field(c, "name", where).is_string()) fail(where + ": name: expected a string");
      mc.name = field(c, "name", where).get<std::string>();
      const double parent = json_reader::number(field(c, "parent", where), where + ".parent");
      if (parent != std::floor(parent) || parent < -1 ||
          parent >= static_cast<double>(m.components.size()))
        fail(where + ": parent " + std::to_string(parent) + " is not an earlier component");
      mc.parent = static_cast<int>(parent);
      const auto& colour = field(c, "colour", where);
      if (!colour.is_array() || colour.size() != 3) fail(where + ": colour: expected 3 numbers");
      for (std::size_t k = 0; k < 3; ++k) {
        const double v = json_reader::number(colour[k], where + ".colour");
        if (v < 0 || v > 1) fail(where + ": colour: outside 0..1");
        mc.colour[k] = static_cast<float>(v);
      }
      if (!field(c, "closed", where).is_boolean()) fail(where + ": closed: expected true or false");
      mc.closed = field(c, "closed", where).get<bool>();
      if (!field(c, "contours", where).is_boolean())
        fail(where + ": contours: expected true or false");
      mc.contours = field(c, "contours", where).get<bool>();
      if (!field(c, "gaze", where).is_boolean()) fail(where + ": gaze: expected true or false");
      mc.gaze = field(c, "gaze", where).get<bool>();
      if (mc.gaze && mc.parent < 0)
        fail(where + ": gaze: a component that follows the gaze has a parent");
      mc.first_vertex = count_of(c, "first_vertex", where, kMaxVertices);
      mc.vertex_count = count_of(c, "vertex_count", where, kMaxVertices);
      if (mc.first_vertex != next_vertex || mc.vertex_count < 3)
        fail(where + ": vertices " + std::to_string(mc.first_vertex) + "+" +
             std::to_string(mc.vertex_count) + " do not follow the previous component's");
      next_vertex += mc.vertex_count;
      mc.triangles.resize(
          static_cast<std::size_t>(count_of(c, "triangles", where, 4 * kMaxVertices)));
      mc.boundary.resize(static_cast<std::size_t>(count_of(c, "boundary", where, kMaxVertices)));
      m.components.push_back(std::move(mc));
    }
    if (next_vertex != m.vertex_count)
      fail(origin + ": the components hold " + std::to_string(next_vertex) + " vertices, not " +
           std::to_string(m.vertex_count));
    const auto& actions = field(h, "actions", origin);
    if (!actions.is_array() || actions.size() > 64) fail(origin + ": actions: expected 0..64");
    std::vector<std::size_t> action_vertices;
    for (const auto& a : actions) {
      const std::string where = origin + ": action " + std::to_string(m.actions.size());
      json_reader::check_keys(a, {"name", "components", "vertices"}, where);
      ModelAction ma;
      if (!field(a, "name", where).is_string()) fail(where + ": name: expected a string");
      ma.name = field(a, "name", where).get<std::string>();
      for (const auto& c : field(a, "components", where)) {
        const double v = json_reader::number(c, where + ".components");
        if (v != std::floor(v) || v < 0 || v >= static_cast<double>(m.components.size()))
          fail(where + ": component " + std::to_string(v) + " out of range");
        ma.components.push_back(static_cast<int>(v));
      }
      action_vertices.push_back(
          static_cast<std::size_t>(count_of(a, "vertices", where, kMaxVertices)));
      m.actions.push_back(std::move(ma));
    }
    const auto& provenance = field(h, "provenance", origin);
    if (!provenance.is_array()) fail(origin + ": provenance: expected [file, hash] pairs");
    for (const auto& entry : provenance) {
      if (!entry.is_array() || entry.size() != 2 || !entry[0].is_string() || !entry[1].is_string())
        fail(origin + ": provenance: expected [file, hash] pairs");
      m.provenance.emplace_back(entry[0].get<std::string>(), entry[1].get<std::string>());
    }

    // The arrays, each checked against the counts.
    ArrayReader r(body, origin);
    const auto vertex_in_range = [&](std::int32_t v, const ModelComponent& c, const char* what) {
      if (v < c.first_vertex || v >= c.first_vertex + c.vertex_count)
        fail(origin + ": component '" + c.name + "': " + what + " index " + std::to_string(v) +
             " is not one of its vertices");
    };
    for (ModelComponent& c : m.components) {
      const auto tris =
          r.take<std::int32_t>(c.triangles.size() * 3, "component '" + c.name + "' triangles");
      for (std::size_t t = 0; t < c.triangles.size(); ++t)
        for (std::size_t k = 0; k < 3; ++k) {
          vertex_in_range(tris[3 * t + k], c, "triangle");
          c.triangles[t][k] = tris[3 * t + k];
        }
      const auto loop =
          r.take<std::int32_t>(c.boundary.size(), "component '" + c.name + "' boundary");
      for (std::size_t k = 0; k < loop.size(); ++k) {
        vertex_in_range(loop[k], c, "boundary");
        c.boundary[k] = loop[k];
      }
    }
    const std::size_t n_keys = m.latitudes_deg.size() * m.longitudes_deg.size();
    const auto finite = [&](const std::vector<float>& v, const std::string& what) {
      for (float x : v)
        if (!std::isfinite(x)) fail(origin + ": " + what + ": a position that is not finite");
    };
    for (std::size_t k = 0; k < n_keys; ++k) {
      m.keys.push_back(r.take<float>(3 * static_cast<std::size_t>(m.vertex_count),
                                     "key view " + std::to_string(k)));
      finite(m.keys.back(), "key view " + std::to_string(k));
    }
    for (std::size_t i = 0; i < m.actions.size(); ++i) {
      ModelAction& a = m.actions[i];
      const auto vs = r.take<std::int32_t>(action_vertices[i], "action '" + a.name + "' vertices");
      for (std::int32_t v : vs) {
        if (v < 0 || v >= m.vertex_count)
          fail(origin + ": action '" + a.name + "': vertex " + std::to_string(v) + " out of range");
        a.vertices.push_back(v);
      }
      for (std::size_t k = 0; k < n_keys; ++k) {
        a.offsets.push_back(
            r.take<float>(3 * a.vertices.size(), "action '" + a.name + "' offsets"));
        finite(a.offsets.back(), "action '" + a.name + "'");
      }
    }
    if (r.left() != 0)
      fail(origin + ": " + std::to_string(r.left()) + " bytes after the arrays the header counts");
    return m;
  });
}

Result<Model> read_model(const std::string& path) {
  auto bytes = read_regular_file(path, kMaxRigBytes * 4, "VDFES model file");
  if (!bytes.ok()) return bytes.error();
  return parse_model(*bytes, path);
}

}  // namespace toonface::vdfes
