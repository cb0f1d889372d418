#!/usr/bin/env bash
# scripts/check/include-layers: every include of src/ runs down the layers (no arrow back up,
# no role including another, no loop).
source "$(dirname "$0")/lib.bash"
expect_exit 0 "include-layers" -- python3 "$SRC/scripts/check/include-layers" || cat out.txt
finish
