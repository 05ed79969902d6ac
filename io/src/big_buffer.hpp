// io's names for the huge-page scratch memory, which lives in one place:
// common/include/forcescape/common/huge_pages.hpp (BigBuffer, reserve_huge).
#pragma once
#include "forcescape/common/huge_pages.hpp"

namespace forcescape::io::detail {
using common::BigBuffer;
using common::reserve_huge;
}  // namespace forcescape::io::detail
