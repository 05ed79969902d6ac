// Tests that need an oracle (python3-gudhi, POT, OpenCV-Python, h5py, R, LAMMPS/LIGGGHTS,
// chromium) or the real data of ../shared/data skip visibly when it is missing, unless the
// environment asks for it: with FORCESCAPE_REQUIRE_ORACLES=1 (resp. FORCESCAPE_REQUIRE_DATA=1)
// the same test FAILS, with a message naming what is missing. CI (.ci/run) sets both, so
// a suite cannot pass by skipping. Use instead of a bare GTEST_SKIP:
//
//   if (!python_has("gudhi")) FORCESCAPE_MISSING_ORACLE() << "python3-gudhi (import gudhi)";
//   if (!fs::exists(f))       FORCESCAPE_MISSING_DATA() << f;
//
// Like GTEST_SKIP/GTEST_FAIL it returns from the current function; in a helper function,
// the caller checks `if (IsSkipped() || HasFatalFailure()) return;`. The python and shell
// tests honour the same variables (tests/support/require.py, exit 77 only when allowed).
#pragma once
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace forcescape::test {

// True when the variable is set to anything but "" or "0".
inline bool env_required(const char* var) {
  const char* v = std::getenv(var);
  return v != nullptr && *v != '\0' && std::strcmp(v, "0") != 0;
}

inline ::testing::TestPartResult::Type missing_result(const char* var) {
  return env_required(var) ? ::testing::TestPartResult::kFatalFailure
                           : ::testing::TestPartResult::kSkip;
}

inline std::string missing_prefix(const char* var, const char* what) {
  return env_required(var) ? std::string(what) + " missing and " + var + "=1: "
                           : std::string(what) + " missing, skipped (" + var +
                                 "=1 makes this a failure): ";
}

}  // namespace forcescape::test

// The gtest macros' own form (GTEST_SKIP is `return GTEST_MESSAGE_(..., kSkip)`), with the
// result type chosen at run time.
#define FORCESCAPE_MISSING_(var, what)                                                    \
  return ::testing::internal::AssertHelper(::forcescape::test::missing_result(var),       \
                                           __FILE__, __LINE__,                            \
                                           ::forcescape::test::missing_prefix(var, what) \
                                               .c_str()) = ::testing::Message()

#define FORCESCAPE_MISSING_ORACLE() FORCESCAPE_MISSING_("FORCESCAPE_REQUIRE_ORACLES", "oracle")
#define FORCESCAPE_MISSING_DATA() FORCESCAPE_MISSING_("FORCESCAPE_REQUIRE_DATA", "shared data")
