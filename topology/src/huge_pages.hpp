// The engine's names for the huge-page helpers, which live in one place:
// common/include/forcescape/common/huge_pages.hpp (kept as a forwarder because the
// cubical engine files include it by this name).
#pragma once
#include "forcescape/common/huge_pages.hpp"

namespace forcescape::topology::detail {
using common::advise_huge_pages;
using common::reserve_huge;
}  // namespace forcescape::topology::detail
