#!/usr/bin/env bash
# The installed eqtune: `cmake --install BUILD --prefix TMP`, then the embedding
# example (examples/embed) built and run against the installed copy both ways: CMake
# (find_package(eqtune), target eqtune::eqtune) and make (pkg-config eqtune). For a shared
# build (-DBUILD_SHARED_LIBS=ON) also: the SONAME, and `nm -D --defined-only` exports exactly
# the functions declared in the installed public headers (the list taken from the compiler,
# gcc -aux-info, not from the version script's own parsing).
# Usage: tests/repo/install_test.sh SOURCE_DIR BUILD_DIR
set -uo pipefail
# the compiler of the build under test (ctest sets CC), for every program built here
CC=${CC:-cc}
export CC
src=$(cd "$1" && pwd)
build=$(cd "$2" && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/eqtune-install.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
ok() { passed=$((passed + 1)); echo "ok: $*"; }
fail() { failed=$((failed + 1)); echo "FAIL: $*"; }
finish() { echo "$passed passed, $failed failed"; [ "$failed" -eq 0 ]; exit $?; }

prefix=$tmp/prefix
if cmake --install "$build" --prefix "$prefix" >"$tmp/install.log" 2>&1; then
  ok "cmake --install $build --prefix \$tmp"
else
  cat "$tmp/install.log"; fail "cmake --install"; finish
fi

# ---- the installed tree --------------------------------------------------------------------
libdir=$(dirname "$(find "$prefix" -name eqtune.pc | head -1)")/..
libdir=$(cd "$libdir" && pwd)
for f in bin/eqtune include/eqtune/eqtune.h include/eqtune/version.h include/eqtune/error.h \
         share/man/man1/eqtune.1; do
  [ -e "$prefix/$f" ] && ok "installed $f" || fail "not installed: $f"
done
for f in pkgconfig/eqtune.pc cmake/eqtune/eqtuneConfig.cmake cmake/eqtune/eqtuneConfigVersion.cmake \
         cmake/eqtune/eqtuneTargets.cmake; do
  [ -e "$libdir/$f" ] && ok "installed lib/$f" || fail "not installed: lib/$f"
done
shared=0
if ls "$libdir"/libeqtune.so* >/dev/null 2>&1; then shared=1; fi
if [ $shared = 1 ]; then
  [ -e "$libdir/libeqtune.so.1" ] && ok "libeqtune.so.1 installed" || fail "no libeqtune.so.1"
else
  [ -e "$libdir/libeqtune.a" ] && ok "libeqtune.a installed" || fail "no libeqtune.a"
fi
version=$("$prefix/bin/eqtune" --version 2>&1)
[[ "$version" == "eqtune "[0-9]* ]] && ok "installed eqtune runs: $version" \
  || fail "installed bin/eqtune --version: $version"

# the umbrella header includes every public header; every header compiles on its own
inc=$prefix/include
for h in "$inc"/eqtune/*.h; do
  b=$(basename "$h")
  [ "$b" = eqtune.h ] && continue
  grep -q "#include \"eqtune/$b\"" "$inc/eqtune/eqtune.h" || fail "eqtune.h does not include eqtune/$b"
  printf '#include <eqtune/%s>\n#include <eqtune/%s>\nint main(void) { return 0; }\n' "$b" "$b" \
    >"$tmp/h.c"
  "$CC" -std=c11 -Wall -Wextra -pedantic -Werror -I"$inc" -c "$tmp/h.c" -o "$tmp/h.o" 2>"$tmp/h.err" \
    || { cat "$tmp/h.err"; fail "eqtune/$b does not compile on its own"; }
done
ok "eqtune.h includes every header; each compiles alone (-std=c11 -pedantic)"
printf '#include <eqtune/version.h>\n#include <stdio.h>\nint main(void) { printf("%%d.%%d.%%d %%s\\n", EQTUNE_VERSION_MAJOR, EQTUNE_VERSION_MINOR, EQTUNE_VERSION_PATCH, EQTUNE_VERSION_STRING); return 0; }\n' >"$tmp/v.c"
if "$CC" -I"$inc" "$tmp/v.c" -o "$tmp/v" && read -r a b < <("$tmp/v") && [ "$a" = "$b" ] \
   && [ "eqtune $b" = "$version" ]; then
  ok "version.h: $a = EQTUNE_VERSION_STRING = eqtune --version"
else
  fail "version.h macros ($("$tmp/v")) disagree with each other or with '$version'"
fi

# ---- the example, both ways ----------------------------------------------------------------
problem=$src/problems/paper.cfg
if cmake -S "$src/examples/embed" -B "$tmp/embed-cmake" -DCMAKE_PREFIX_PATH="$prefix" \
     >"$tmp/cmake.log" 2>&1 && cmake --build "$tmp/embed-cmake" >>"$tmp/cmake.log" 2>&1; then
  ok "examples/embed built with find_package(eqtune)"
else
  cat "$tmp/cmake.log"; fail "examples/embed with CMake"
fi
cp -r "$src/examples/embed" "$tmp/embed-make"
rm -rf "$tmp/embed-make/build"
pcflags=--static
[ $shared = 1 ] && pcflags=
if PKG_CONFIG_PATH="$libdir/pkgconfig" make -C "$tmp/embed-make" PKG_CONFIG_FLAGS="$pcflags" \
     CFLAGS="-O2 -Wall -Wextra -Werror" >"$tmp/make.log" 2>&1; then
  ok "examples/embed built with make and pkg-config ${pcflags:-(shared)}"
else
  cat "$tmp/make.log"; fail "examples/embed with make"
fi
out_cmake=$("$tmp/embed-cmake/embed" "$problem" 2>&1); rc_cmake=$?
out_make=$(LD_LIBRARY_PATH="$libdir" "$tmp/embed-make/embed" "$problem" 2>&1); rc_make=$?
echo "$out_cmake" | sed 's/^/    /'
if [ $rc_cmake = 0 ] && [ $rc_make = 0 ] && [ "$out_cmake" = "$out_make" ] \
   && grep -q '^peak1 .* Hz' <<<"$out_cmake"; then
  ok "both builds run and print the same peaks"
else
  fail "embed runs: cmake rc $rc_cmake, make rc $rc_make; make printed: $out_make"
fi
# the same peak1 frequency as the command
want=$("$prefix/bin/eqtune" peaks "$problem" --format json --quiet 2>/dev/null | python3 -c \
  'import json,sys; d=json.load(sys.stdin); print("%.3f" % d["peak1"]["frequency_Hz"])' 2>/dev/null)
got=$(awk '$1=="peak1"{print $2}' <<<"$out_cmake")
[ -n "$want" ] && [ "$want" = "$got" ] && ok "peak1 $got Hz as eqtune peaks" \
  || fail "peak1: embed $got Hz, eqtune peaks '$want' Hz"
if [ $shared = 1 ]; then
  # the whole output first: with pipefail, `ldd | grep -q` fails when grep exits at its match
  # before ldd has written the rest (SIGPIPE), as it once did in CI
  deps=$(ldd "$tmp/embed-cmake/embed")
  grep -q "libeqtune.so.1 => $libdir" <<<"$deps" \
    && ok "the CMake build runs on the installed libeqtune.so.1" || fail "embed does not use $libdir/libeqtune.so.1: $deps"
fi

# ---- shared: SONAME and the exported symbols -----------------------------------------------
if [ $shared = 1 ]; then
  so=$(readlink -f "$libdir/libeqtune.so")
  soname=$(readelf -d "$so" | sed -n 's/.*Library soname: \[\(.*\)\]/\1/p')
  [ "$soname" = libeqtune.so.1 ] && ok "SONAME $soname ($(basename "$so"))" || fail "SONAME '$soname'"
  printf '#include <eqtune/eqtune.h>\n' >"$tmp/all.c"
  cc -std=c11 -I"$inc" -aux-info "$tmp/aux.txt" -c "$tmp/all.c" -o "$tmp/all.o"
  # the function name is the identifier right before the parameter list
  # (static inline helpers of the headers, e.g. eqtune_comfort_value, are not library symbols)
  grep -F "$inc/eqtune/" "$tmp/aux.txt" | grep -v ' static ' | sed 's|^/\*[^*]*\*/ *||' \
    | sed -E 's/^[^(]*[^A-Za-z0-9_]([A-Za-z_][A-Za-z0-9_]*) \(.*/\1/' >"$tmp/declared.f"
  # and the data they declare extern (e.g. eqtune_statistic_names[])
  cc -std=c11 -I"$inc" -E -P "$tmp/all.c" | grep -E '^extern [^(]*[^A-Za-z0-9_]eqtune_[A-Za-z0-9_]+ *(\[[^]]*\])? *;' \
    | sed -E 's/.*[^A-Za-z0-9_](eqtune_[A-Za-z0-9_]+) *(\[[^]]*\])? *;.*/\1/' >>"$tmp/declared.f"
  sort -u "$tmp/declared.f" >"$tmp/declared"
  # functions and data the library defines (T, D, B, R...); the version node (A) is no symbol
  nm -D --defined-only "$so" | awk '$2 != "A" {print $3}' | sed 's/@.*//' | sort -u >"$tmp/exported"
  extra=$(comm -13 "$tmp/declared" "$tmp/exported")
  missing=$(comm -23 "$tmp/declared" "$tmp/exported")
  n=$(wc -l <"$tmp/exported")
  [ -z "$extra" ] && ok "nm -D: all $n exported symbols are declared in include/eqtune/*.h" \
    || fail "exported but not in the public headers: $(echo $extra)"
  [ -z "$missing" ] && ok "every function and extern datum of the public headers is exported" \
    || fail "declared in the public headers but not exported: $(echo $missing)"
fi
finish
