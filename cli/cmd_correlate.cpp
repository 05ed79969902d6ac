// Placeholder: this subcommand is not built yet; it says so and fails.
#include <stdexcept>

#include "commands.hpp"

namespace forcescape::cli {
int cmd_xcorr(const Argv&) { throw std::runtime_error("not implemented yet"); }
int cmd_movcorr(const Argv&) { throw std::runtime_error("not implemented yet"); }
int cmd_events(const Argv&) { throw std::runtime_error("not implemented yet"); }
int cmd_epoch(const Argv&) { throw std::runtime_error("not implemented yet"); }
}  // namespace forcescape::cli
