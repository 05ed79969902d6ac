// dim 1 of 3D cubical grids (being written).
#include <stdexcept>

#include "cubical_internal.hpp"

namespace forcescape::topology::detail {

void cubical_h1_3d(const std::vector<std::uint32_t>&, const std::vector<std::uint32_t>&,
                   const PaddedLayout&, const std::function<double(std::uint32_t)>&, bool, double,
                   std::vector<PersistencePoint>&) {
  throw std::invalid_argument("dim 1 of 3D grids is not implemented yet");
}

}  // namespace forcescape::topology::detail
