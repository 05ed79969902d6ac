#include "forcescape/dem/measure_table.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "forcescape/common/number_format.hpp"

namespace forcescape::dem {
namespace {

using S = StaticMeasures;
using D = DynamicMeasures;

// One row per column: name, integer, dynamic, value. Keep this order: it is the CSV's.
#define FS_STATIC_INT(field) {#field, true, false, [](const S& m, const D&) { return static_cast<double>(m.field); }}
#define FS_STATIC(field) {#field, false, false, [](const S& m, const D&) { return m.field; }}
#define FS_STRESS(name, k) {name, false, false, [](const S& m, const D&) { return m.stress[k]; }}
#define FS_DYNAMIC(field) {#field, false, true, [](const S&, const D& d) { return d.field; }}

constexpr MeasureColumn kColumns[] = {
    FS_STATIC_INT(n_particles),
    FS_STATIC_INT(n_contacts),
    FS_STATIC(mean_fn),
    FS_STATIC(mean_ft),
    FS_STATIC(mean_ft_over_fn),
    FS_STATIC(coordination),
    FS_STATIC(median_ft_over_fn),
    FS_STATIC_INT(n_tensile),
    FS_STATIC(sliding_fraction),
    FS_STATIC(mobile_ratio),
    FS_STATIC_INT(n_wall_contacts),
    FS_STATIC(z_grains),
    FS_STATIC_INT(n_rattlers),
    FS_STATIC(c_star),
    FS_STATIC(ke_trans),
    FS_STATIC(ke_rot),
    FS_STATIC(pe_grav),
    FS_STATIC(pe_elastic),
    FS_STRESS("stress_xx", 0),
    FS_STRESS("stress_yy", 1),
    FS_STRESS("stress_zz", 2),
    FS_STRESS("stress_xy", 3),
    FS_STRESS("stress_xz", 4),
    FS_STRESS("stress_yz", 5),
    FS_STATIC(pressure),
    FS_STATIC(pressure_kinetic),
    FS_STATIC(volume_fraction),
    FS_STATIC(speed_mean),
    FS_STATIC(speed_std),
    FS_DYNAMIC(broken_ratio),
    FS_DYNAMIC(mean_fn_broken),
    FS_DYNAMIC(percolation_lr),
    FS_DYNAMIC(percolation_tb),
};

#undef FS_STATIC_INT
#undef FS_STATIC
#undef FS_STRESS
#undef FS_DYNAMIC

}  // namespace

std::span<const MeasureColumn> measure_columns() noexcept { return kColumns; }

const MeasureColumn& measure_column(std::string_view name) {
  for (const auto& c : kColumns)
    if (name == c.name) return c;
  std::string names;
  for (const auto& c : kColumns) {
    if (!names.empty()) names += ", ";
    names += c.name;
  }
  throw std::invalid_argument("unknown classical measure '" + std::string(name) + "' (one of " + names + ")");
}

void append_measure_field(std::string& out, const MeasureColumn& c, double value) {
  if (!std::isfinite(value)) return;
  if (c.integer)
    common::append_int(out, static_cast<std::int64_t>(value));
  else
    common::append_double(out, value);
}

}  // namespace forcescape::dem
