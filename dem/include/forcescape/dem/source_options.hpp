// Text forms of the import options shared by the `dem` subcommands and run files:
// wall lists ("3,4"), vectors ("0,-9.81,0"). Throw std::invalid_argument with a message
// that names the option.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "forcescape/dem/vec3.hpp"

namespace forcescape::dem {

std::vector<std::int64_t> parse_id_list(const std::string& s, const std::string& option);
Vec3 parse_vec3(const std::string& s, const std::string& option);
// "id=pid,x=px": (standard name, header) pairs of CSV particle columns (empty: none).
// `label` names the option in the message ("--particle-columns", "dem.particle_columns").
std::vector<std::pair<std::string, std::string>> parse_column_names(const std::string& s, const std::string& label);

}  // namespace forcescape::dem
