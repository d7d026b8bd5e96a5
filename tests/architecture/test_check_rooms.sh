#!/bin/bash
# The checker must see each kind of violation: a fake tree with one of each, and a clean one.
set -euo pipefail
CHECK="$(dirname "$0")/check_rooms.sh"
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
mk() { mkdir -p "$(dirname "$W/$1")"; printf '%s\n' "$2" > "$W/$1"; }
mk libcore/base/errors.hpp '#pragma once'
mk libcore/io/h5.cpp '#include "base/errors.hpp"'
mk libcore/cli/runner.cpp '#include "io/h5.hpp"'
mk libcore/dem/system.cpp '#include "hwy/highway.h"'
mk tools/a/main.cpp $'#include "cli/runner.hpp"\n#include "local.hpp"'
mk tools/a/local.hpp '#pragma once'
out=$(bash "$CHECK" "$W") || fail "clean tree refused: $out"
mk libcore/io/back.cpp '#include "cli/runner.hpp"'              # io may not include cli
mk libcore/newroom/x.cpp '#include "base/errors.hpp"'           # a room without a rule
mk tools/b/main.cpp '#include "../a/local.hpp"'                 # another tool's file
mk tools/c/main.cpp '#include "other.hpp"'                      # not in this tool's folder
mk libcore/dem/bad.cpp '#include "tools/a/local.hpp"'           # libcore includes a tool
rc=0; out=$(bash "$CHECK" "$W") || rc=$?
[ $rc -ne 0 ] || fail "violations passed"
for want in 'libcore/io/back.cpp:1: libcore/io may not include "cli/runner.hpp"' \
            'libcore/newroom: a room without a rule' \
            "tools/b/main.cpp:1: a tool includes another tool's file" \
            'tools/c/main.cpp:1: "other.hpp" is not a file of this tool' \
            'libcore includes a tool'; do
  grep -qF "$want" <<<"$out" || fail "not reported: $want"$'\n'"$out"
done
echo "PASS: the clean tree passes; 5 kinds of violation are each reported"
