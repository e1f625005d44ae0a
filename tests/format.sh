#!/bin/sh
# Fails when a C++ file of the project is not formatted with the root .clang-format.
top=${1:-.}
cd "$top" || exit 1
files=$(git ls-files '*.h' '*.cpp' 2>/dev/null)
[ -n "$files" ] || files=$(find platform capture tracking synth render live app fixtures tests bench -name '*.h' -o -name '*.cpp')
# shellcheck disable=SC2086
clang-format --dry-run --Werror $files || { echo "format: run clang-format -i on the files above"; exit 1; }
echo "format: ok"
