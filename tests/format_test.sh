#!/usr/bin/env bash
# Every C and C++ source of the repository is formatted as .clang-format says (clang-format
# --dry-run --Werror): prints the files that are not, and fails. Usage: format_test.sh SOURCE_DIR
set -uo pipefail
src=${1:?usage: format_test.sh SOURCE_DIR}
cd "$src" || exit 1
command -v clang-format >/dev/null || { echo "format_test: clang-format not found"; exit 1; }
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files --cached --others --exclude-standard '*.cpp' '*.hpp' '*.h' '*.c')
else
  mapfile -t files < <(find . -path ./build -prune -o \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.c' \) -print)
fi
bad=()
for f in "${files[@]}"; do
  case "$f" in tests/common/dds/unsupported_idl/*|./tests/common/dds/unsupported_idl/*) continue ;; esac
  [ -f "$f" ] || continue
  clang-format --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
echo "format_test: ${#files[@]} files, ${#bad[@]} not formatted"
if [ ${#bad[@]} -gt 0 ]; then
  printf '  %s\n' "${bad[@]}"
  echo "format with: clang-format -i FILE (the repository's .clang-format)"
  exit 1
fi
