#!/bin/bash
# scripts/demo-runs, `make demo`'s loop, with a stand-in for multilift whose exit status
# is named by the scenario's file name: a run that failed (1), lost the load (4) or
# crashed (5) is named at the end and the demo goes on; bad input (2) stops it there.
set -u
demo_runs=$1/scripts/demo-runs
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cat >"$dir/multilift" <<'STUB'
#!/bin/bash
echo "$2" >>"$(dirname "$0")/ran"
case $(basename "$2" .yaml) in ok*) exit 0 ;; fails) exit 1 ;; lost) exit 4 ;; crashed) exit 5 ;; bad) exit 2 ;; esac
exit 99
STUB
chmod +x "$dir/multilift"
fail() { echo "FAIL: $*"; exit 1; }

out=$("$demo_runs" "$dir/multilift" ok1.yaml fails.yaml lost.yaml crashed.yaml ok2.yaml) ||
  fail "outcomes stopped the demo (status $?): $out"
[ "$(wc -l <"$dir/ran")" -eq 5 ] || fail "not every scenario ran: $(cat "$dir/ran")"
grep -qx "demo-runs: 2 of 5 runs completed" <<<"$out" || fail "no count: $out"
for line in "fails: failed (exit status 1)" "lost: lost (exit status 4)" "crashed: crashed (exit status 5)"; do
  grep -qxF "  $line" <<<"$out" || fail "'$line' not named: $out"
done

rm "$dir/ran"
"$demo_runs" "$dir/multilift" ok1.yaml bad.yaml ok2.yaml >/dev/null 2>"$dir/err"
rc=$?
[ "$rc" -eq 2 ] || fail "bad input gave status $rc, not 2"
[ "$(cat "$dir/ran")" = "$(printf 'ok1.yaml\nbad.yaml')" ] || fail "the demo went on after bad input"
grep -q "bad.yaml: multilift run exited with status 2; stopping" "$dir/err" || fail "no message: $(cat "$dir/err")"

out=$("$demo_runs" "$dir/multilift" ok1.yaml ok2.yaml) || fail "status $? for two completed runs"
grep -q "did not" <<<"$out" && fail "completed runs named as not: $out"
echo "demo-runs: outcomes named, bad input stops"
