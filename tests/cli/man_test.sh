#!/usr/bin/env bash
# The man page eqtune(1) (man/eqtune.1) against the command's help texts: regenerated with
# man/mkman.py (help2man over eqtune --help and every eqtune COMMAND --help) it must equal the
# checked-in page (the .TH date line aside), it must render with `man -l` without warnings, and
# the rendered page must describe every command that `eqtune --help` lists and every option of
# each command's --help. Skipped (exit 77) when help2man or man is not installed.
# Usage: tests/cli/man_test.sh EQTUNE SOURCE_DIR
# To update the page after a help text changed: cmake --build build --target eqtune-man
set -uo pipefail
eqtune=$1 src=$2
for p in help2man man python3; do
  command -v $p >/dev/null || { echo "SKIP: $p is not installed (apt-get install help2man man-db)"; exit 77; }
done
tmp=$(mktemp -d "${TMPDIR:-/tmp}/eqtune-man.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
ok() { passed=$((passed + 1)); echo "ok: $*"; }
fail() { failed=$((failed + 1)); echo "FAIL: $*"; }

page=$src/man/eqtune.1
if python3 "$src/man/mkman.py" "$eqtune" "$tmp/eqtune.1"; then
  if diff <(grep -v '^\.TH ' "$page") <(grep -v '^\.TH ' "$tmp/eqtune.1") >"$tmp/diff"; then
    ok "man/eqtune.1 is what the help texts generate"
  else
    head -40 "$tmp/diff"
    fail "man/eqtune.1 differs from the help texts: cmake --build build --target eqtune-man"
  fi
else
  fail "man/mkman.py failed"
fi
if MANWIDTH=80 LC_ALL=C.UTF-8 man --warnings -l "$page" >"$tmp/page.txt" 2>"$tmp/warn" && [ ! -s "$tmp/warn" ] \
   && [ "$(wc -l <"$tmp/page.txt")" -gt 100 ]; then
  ok "man -l renders $(wc -l <"$tmp/page.txt") lines, no warnings"
else
  cat "$tmp/warn"; fail "man -l $page"
fi
for s in NAME SYNOPSIS DESCRIPTION COMMANDS "EXIT STATUS" FILES "SEE ALSO"; do
  grep -q "^$s" "$tmp/page.txt" || fail "no section $s"
done
commands=$("$eqtune" --help | sed -n '/^commands:/,/^$/p' | awk 'NF >= 2 {print $1}')
n=0
# grep -q on a here-string, not at the end of a pipe: with pipefail a pipe fails when grep exits
# at its match before the writer has finished (SIGPIPE)
flat=$(tr -s ' \n' '  ' <"$tmp/page.txt")
for c in $commands; do
  n=$((n + 1))
  grep -q "^   $c\$" "$tmp/page.txt" || fail "no subsection for command $c"
  grep -q "eqtune $c PROBLEM.cfg" <<<"$flat" || fail "no usage line for command $c"
  for o in $("$eqtune" "$c" --help | grep -o '^  --[A-Za-z-]*' | sort -u); do
    # the option must be described within the command's subsection
    grep -q -- "^       $o" <<<"$(sed -n "/^   $c\$/,/^   [a-z]*\$/p" "$tmp/page.txt")" \
      || fail "eqtune $c: option $o not in its subsection"
  done
done
[ "$n" -ge 9 ] && ok "all $n commands of eqtune --help, each with every option of its --help" \
  || fail "only $n commands found in eqtune --help"
grep -q "Exit status 3" "$tmp/page.txt" && ok "exit statuses listed" || fail "exit status 3 missing"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
