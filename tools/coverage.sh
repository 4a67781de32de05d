#!/bin/sh
# Line and branch coverage of core/ and mc/ over the whole test suite (C++, command line, Python,
# the installed-package consumer). Builds the coverage preset, runs every test from zeroed counters and
# prints gcovr's summary; writes build/coverage/coverage.txt (per file) and coverage.html.
set -eu
cd "$(dirname "$0")/.."
cmake --preset coverage
cmake --build --preset coverage
find build/coverage -name '*.gcda' -delete
ctest --preset coverage
# Branches the compiler adds for exceptions and for code it proves unreachable are not decisions in
# mmrel's source; gcovr leaves them out of the branch figure.
set -- --root . --object-directory build/coverage --filter 'core/' --filter 'mc/' \
  --exclude-throw-branches --exclude-unreachable-branches
gcovr "$@" --output build/coverage/coverage.txt
gcovr "$@" --html-details --output build/coverage/coverage.html
gcovr "$@" --print-summary --output /dev/null
