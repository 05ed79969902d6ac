// ColumnMap: which `dump local` column holds what (docs/cli.md, diagram dem --columns MAP). A
// `dump local` header names compute references (c_pgl[13]), not meanings, so the
// meaning comes from the user: "field=column,...", column = a name exactly as in the
// ITEM: ENTRIES line or a 1-based position.
//
// Fields: id1, id2 (required); the normal force as fn (signed magnitude, > 0 repulsive)
// and/or fnx,fny[,fnz]; or the total force on id1 as fx,fy[,fz] (split along the centre
// line); the tangential force as ft and/or ftx,fty[,ftz]; optional overlap (also
// "delta") and area. Any other field is an error (a typo must not be ignored).
#pragma once
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace forcescape::dem {

enum class MapField : int {
  id1, id2, fn, fnx, fny, fnz, fx, fy, fz, ft, ftx, fty, ftz, overlap, area, count
};
inline constexpr int kMapFieldCount = static_cast<int>(MapField::count);
const char* map_field_name(MapField f);

struct ColumnRef {
  std::string name;  // as given
  int position = 0;  // 1-based when given as a number, else 0
};

class ColumnMap {
 public:
  // Parses "field=column,...". Throws std::invalid_argument with a readable message on
  // unknown or repeated fields, or an incomplete combination (id1/id2 missing, fnx
  // without fny, fn-kind and fx-kind both given, ...).
  static ColumnMap parse(const std::string& text);

  bool has(MapField f) const { return refs_[static_cast<int>(f)].has_value(); }
  const std::optional<ColumnRef>& ref(MapField f) const { return refs_[static_cast<int>(f)]; }
  std::string text() const { return text_; }

  // Column indices (0-based, -1 = not mapped) for one ENTRIES header. Throws
  // std::invalid_argument naming the missing column when a reference does not resolve.
  std::array<int, kMapFieldCount> resolve(const std::vector<std::string>& columns) const;

 private:
  std::array<std::optional<ColumnRef>, kMapFieldCount> refs_{};
  std::string text_;
};

// Resolves one column reference (name or 1-based position) against a header; -1 if none.
int resolve_column(const std::string& ref, const std::vector<std::string>& columns);

}  // namespace forcescape::dem
