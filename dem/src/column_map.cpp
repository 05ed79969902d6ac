// ColumnMap parsing and resolution (docs/cli.md, diagram dem --columns MAP).
#include "forcescape/dem/column_map.hpp"

#include <charconv>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "forcescape/common/split.hpp"

namespace forcescape::dem {

namespace {
constexpr const char* kNames[kMapFieldCount] = {"id1", "id2", "fn",  "fnx", "fny",
                                                "fnz", "fx",  "fy",  "fz",  "ft",
                                                "ftx", "fty", "ftz", "overlap", "area"};

std::string trim(const std::string& s) {
  std::size_t b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}
}  // namespace

const char* map_field_name(MapField f) { return kNames[static_cast<int>(f)]; }

ColumnMap ColumnMap::parse(const std::string& text) {
  ColumnMap m;
  m.text_ = text;
  const std::vector<std::string_view> items = common::split_fields(text, ',');
  for (std::size_t k_item = 0; k_item < items.size(); ++k_item) {
    const std::string item = trim(std::string(items[k_item]));
    if (item.empty()) {
      if (k_item + 1 == items.size()) break;  // a trailing comma
      throw std::invalid_argument("column map: empty entry in '" + text + "'");
    }
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw std::invalid_argument("column map: '" + item + "' is not field=column");
    std::string key = trim(item.substr(0, eq)), col = trim(item.substr(eq + 1));
    if (key == "delta") key = "overlap";
    int idx = -1;
    for (int k = 0; k < kMapFieldCount; ++k)
      if (key == kNames[k]) idx = k;
    if (idx < 0)
      throw std::invalid_argument("column map: unknown field '" + key +
                                  "' (fields: id1 id2 fn fnx fny fnz fx fy fz ft ftx fty ftz overlap area)");
    if (col.empty()) throw std::invalid_argument("column map: field '" + key + "' has no column");
    if (m.refs_[idx]) throw std::invalid_argument("column map: field '" + key + "' given twice");
    ColumnRef r;
    r.name = col;
    int pos = 0;
    auto res = std::from_chars(col.data(), col.data() + col.size(), pos);
    if (res.ec == std::errc() && res.ptr == col.data() + col.size()) {
      if (pos < 1) throw std::invalid_argument("column map: positions are 1-based ('" + item + "')");
      r.position = pos;
    }
    m.refs_[idx] = r;
  }
  auto has = [&](MapField f) { return m.has(f); };
  if (!has(MapField::id1) || !has(MapField::id2))
    throw std::invalid_argument("column map: id1 and id2 are required");
  auto vec_ok = [&](MapField a, MapField b, MapField c, const char* what) {
    if (has(a) != has(b) || (has(c) && !has(a)))
      throw std::invalid_argument(std::string("column map: ") + what + " needs its x and y components");
  };
  vec_ok(MapField::fnx, MapField::fny, MapField::fnz, "the normal force vector fnx,fny[,fnz]");
  vec_ok(MapField::fx, MapField::fy, MapField::fz, "the total force fx,fy[,fz]");
  vec_ok(MapField::ftx, MapField::fty, MapField::ftz, "the tangential force vector ftx,fty[,ftz]");
  const bool normal = has(MapField::fn) || has(MapField::fnx);
  const bool total = has(MapField::fx);
  if (normal && total)
    throw std::invalid_argument("column map: give the normal force (fn / fnx,fny) or the total force (fx,fy), not both");
  if (total && (has(MapField::ft) || has(MapField::ftx)))
    throw std::invalid_argument("column map: with the total force fx,fy the tangential part is computed; do not map ft");
  if (!normal && !total)
    throw std::invalid_argument("column map: no force columns (fn, fnx,fny[,fnz] or fx,fy[,fz])");
  return m;
}

int resolve_column(const std::string& ref, const std::vector<std::string>& columns) {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (columns[k] == ref) return static_cast<int>(k);
  int pos = 0;
  auto res = std::from_chars(ref.data(), ref.data() + ref.size(), pos);
  if (res.ec == std::errc() && res.ptr == ref.data() + ref.size() && pos >= 1 &&
      pos <= static_cast<int>(columns.size()))
    return pos - 1;
  return -1;
}

std::array<int, kMapFieldCount> ColumnMap::resolve(const std::vector<std::string>& columns) const {
  std::array<int, kMapFieldCount> out;
  out.fill(-1);
  for (int k = 0; k < kMapFieldCount; ++k) {
    if (!refs_[k]) continue;
    const ColumnRef& r = *refs_[k];
    // A name match wins; a number is a position only when no column has that name.
    int c = resolve_column(r.name, columns);
    if (c < 0) {
      std::string have;
      for (const auto& n : columns) have += (have.empty() ? "" : " ") + n;
      throw std::invalid_argument(
          "column map: " + std::string(kNames[k]) + "=" + r.name +
          (r.position ? " is beyond the " + std::to_string(columns.size()) + " columns"
                      : " names no column") +
          " (ENTRIES: " + have + ")");
    }
    out[k] = c;
  }
  return out;
}

}  // namespace forcescape::dem
