// Placeholder: this subcommand is not built yet; it says so and fails.
#include <stdexcept>

#include "commands.hpp"

namespace forcescape::cli {
int cmd_export(const Argv&) { throw std::runtime_error("not implemented yet"); }
}  // namespace forcescape::cli
