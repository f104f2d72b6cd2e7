#!/usr/bin/env bash
# Static half of the security promises (docs/reliability.md), run by CTest (safety_check) and so
# by CI. Fails, naming file:line, if first-party code (model sim daq db record twin report monitor
# app):
#   1. runs a shell or another program (system, popen, exec*, posix_spawn, wordexp: no ~ or $
#      expansion of paths either);
#   2. opens a listening socket (listen, an Asio acceptor) anywhere but the live monitor's one
#      server, monitor/src/http_server.cpp (issue 17: read-only, loopback unless a token is
#      given; its promises are tested in tests/monitor) — the tcp: source is a client;
#   3. builds SQL text out of values: a prepare()/exec()/Statement() argument that concatenates
#      (+, fmt::format, to_string) anything but the allow-listed identifiers below, each a
#      compile-time constant of our own. Values always go through bound parameters.
set -euo pipefail
cd "$(dirname "$0")/.."
read -r -a dirs <<< "${CHECK_SAFETY_DIRS:-model sim daq db record twin report monitor app}"
fail=0
report() { echo "check-safety: $1"; fail=1; }

# Code lines only: drop // comments and lines inside /* */ blocks are rare here; keep it simple.
code_grep() { grep -rnE --include='*.cpp' --include='*.hpp' "$1" "${dirs[@]}" | grep -vE '^[^:]+:[0-9]+:\s*(//|\*)' || true; }

while IFS= read -r hit; do [ -n "$hit" ] && report "runs a program or expands a path: $hit"; done < <(
  code_grep '(^|[^_[:alnum:]])(std::)?(system|popen|wordexp|execl|execlp|execle|execv|execvp|execvpe|posix_spawnp?)\s*\(')
listener=monitor/src/http_server.cpp
while IFS= read -r hit; do [ -n "$hit" ] && report "listens: $hit"; done < <(
  code_grep '(::|[^_[:alnum:]])listen\s*\(|acceptor' | grep -v "^$listener:")
# ... and that one listener binds the loopback address unless a token is set.
if [ -f "$listener" ] && ! grep -q 'is_loopback_address(options.address) && options.token.empty()' "$listener"; then
  report "$listener: the non-loopback-needs-a-token check is gone"
fi

# SQL built from pieces: a prepare()/exec()/Statement() call, or an SQL literal (SELECT, INSERT,
# UPDATE, DELETE, ...), concatenated with something. Allowed splices (identifiers, never values):
#   `+ table +`  a `const char* table` parameter, called with our own table-name literals
#                (catalog.cpp, experiments.cpp, simulations.cpp);
#   `cSelect`    a constexpr column list (simulations.cpp); `cPredictionSelect` the same (predictions.cpp),
#                `cCalibrationSelect` too (calibrations.cpp);
#   table_export.cpp: the table name is first checked against the file's own sqlite_master;
#   the PRAGMA user_version of a migration step (our own integer: PRAGMA takes no parameters).
allowed='\+ table \+|std::string\(cSelect\)|std::string\(cPredictionSelect\)|std::string\(cCalibrationSelect\)|PRAGMA user_version = " \+ std::to_string\(version \+ 1\)'
while IFS= read -r hit; do
  [ -z "$hit" ] && continue
  echo "$hit" | grep -qE "$allowed" && continue
  report "SQL text built from values: $hit"
done < <( {
  code_grep '(prepare|exec|Statement)\s*\(.*(\+|fmt::format|to_string|\.append\()' | grep -vE 'fail\(|throw '
  code_grep '"(SELECT|INSERT|UPDATE|DELETE|REPLACE|CREATE|DROP|ALTER|PRAGMA) [^"]*" *\+' ; } | sort -u)
# Where `table` is spliced into a prepared statement, it must be a const char* (one of our
# literals), never a string that could carry user text; table_export.cpp validates its std::string.
while IFS= read -r f; do
  [ "$f" = db/src/table_export.cpp ] && continue
  if grep -nE '(std::string|std::string_view)\s*&?\s*table\b' "$f" >/dev/null; then
    report "$f: a spliced table name must be a const char* constant, not a string"
  fi
done < <(grep -rlE --include='*.cpp' 'prepare\(.*\+ table \+' "${dirs[@]}" || true)
if grep -nE '"SELECT \* FROM \\"" \+ table' db/src/table_export.cpp >/dev/null 2>&1 &&
   ! grep -nE 'std::find\(names\.begin\(\), names\.end\(\), table\)' db/src/table_export.cpp >/dev/null; then
  report "db/src/table_export.cpp: table name no longer checked against sqlite_master before use"
fi

if [ "$fail" -ne 0 ]; then exit 1; fi
echo "check-safety: ok (no shell or exec, one listener (the monitor's), SQL values only bound)"
