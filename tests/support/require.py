"""The python side of tests/support/require.hpp: a test script that cannot run because an
oracle (a python module, a program) or ../shared/data is missing exits 77 (ctest's
SKIP_RETURN_CODE: skipped visibly), unless FORCESCAPE_REQUIRE_ORACLES=1 (resp.
FORCESCAPE_REQUIRE_DATA=1) is set: then it prints what is missing and exits 1 (a failure).
CI (.ci/run) sets both.

    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
    from require import missing_oracle, missing_data
    missing_oracle("python3-gudhi (import gudhi: No module named 'gudhi')")   # does not return
"""
import os
import sys


def required(var):
    return os.environ.get(var, "") not in ("", "0")


def _missing(var, kind, what, code=77):
    if required(var):
        print(f"FAIL: {kind} missing and {var}=1: {what}", file=sys.stderr)
        sys.exit(1)
    print(f"SKIP: {kind} missing ({var}=1 makes this a failure): {what}")
    sys.exit(code)


def missing_oracle(what):
    _missing("FORCESCAPE_REQUIRE_ORACLES", "oracle", what)


def missing_data(what):
    _missing("FORCESCAPE_REQUIRE_DATA", "shared data", what)
