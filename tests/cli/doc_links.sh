#!/usr/bin/env bash
# scripts/check/doc-links: every link of README.md and docs/ resolves (Markdown links, and the
# repository paths the prose names).
source "$(dirname "$0")/lib.bash"
git -C "$SRC" rev-parse --git-dir >/dev/null 2>&1 || { echo "SKIP: $SRC is not a git checkout"; exit 77; }
expect_exit 0 "doc-links" -- python3 "$SRC/scripts/check/doc-links" || cat out.txt
finish
