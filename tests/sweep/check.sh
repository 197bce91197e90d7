#!/usr/bin/env bash
# smc sweep end to end (docs/sweeps.md): determinism across runs, threads and
# MPI ranks; `smc run --sample K` reproduces row K; a killed sweep resumed
# equals an uninterrupted one; SIGINT keeps the finished rows (exit 130);
# progress on stderr; bad arguments exit 2 with nothing written.
# Usage: check.sh SMC_BINARY WORK_DIR
set -euo pipefail
smc=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
py=/usr/bin/python3
case_=wmr-ch5-lemniscate-uncertain

# 1. the same sweep twice, on 1 and 2 threads: the same bytes
"$smc" sweep $case_ --samples 6 --seed 11 --threads 1 --out a --no-figures >a.out 2>a.err
"$smc" sweep $case_ --samples 6 --seed 11 --threads 2 --out b --no-figures >/dev/null 2>&1
cmp a/sweep.csv b/sweep.csv || fail "1 and 2 threads differ"
cmp a/traces.csv b/traces.csv || fail "traces differ across threads"
[ "$(wc -l <a/sweep.csv)" -eq 7 ] || fail "expected a header and 6 rows"
grep -q "6/6 samples" a.err || fail "no progress line on stderr: $(cat a.err)"
grep -q "ETA" a.err || fail "the progress line shows no ETA"
grep -q "completed 6/6" a.out || fail "summary: $(cat a.out)"
# another seed: other samples
"$smc" sweep $case_ --samples 6 --seed 12 --out c --no-figures >/dev/null 2>&1
cmp -s a/sweep.csv c/sweep.csv && fail "seeds 11 and 12 gave the same sweep"

# 2. smc run --sample K --seed S reproduces row K (its initial state, its realisation)
"$smc" run $case_ --sample 4 --seed 11 --out r4 --no-figures >/dev/null
$py - <<'PY' || fail "run --sample 4 differs from the sweep's row 4"
import csv, json
row = [r for r in csv.DictReader(open("a/sweep.csv")) if r["sample"] == "4"][0]
m = json.load(open("r4/metrics.json"))
assert m["sample"] == {"index": 4, "seed": 11, "random_realisation": True}, m["sample"]
assert repr(m["parameters"]["robot.x0"]) == row["robot.x0"], (m["parameters"]["robot.x0"], row["robot.x0"])
for k in ("max_abs_u", "reaching_time", "chattering_index"):
    assert repr(float(m[k])) == row[k], (k, m[k], row[k])
# the realisation is drawn, not the fixed one: sample 4 differs from the plain run
PY
"$smc" run $case_ --out plain --no-figures >/dev/null
$py -c "
import json,sys
a=json.load(open('plain/metrics.json'));b=json.load(open('r4/metrics.json'))
sys.exit(0 if a['max_abs_u']!=b['max_abs_u'] else 1)" || fail "the sample ran the fixed realisation"

# 3. killed (SIGKILL) after a few rows, then --resume: equals the uninterrupted sweep
"$smc" sweep $case_ --samples 60 --seed 2 --threads 2 --out full --no-figures >/dev/null 2>&1
"$smc" sweep $case_ --samples 60 --seed 2 --threads 1 --out killed --no-figures >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 2000); do
  [ -f killed/sweep.csv ] && [ "$(wc -l <killed/sweep.csv)" -ge 6 ] && break
  sleep 0.01
done
kill -9 $pid 2>/dev/null || true
wait $pid 2>/dev/null || true
rows=$(($(wc -l <killed/sweep.csv) - 1))
[ "$rows" -lt 60 ] || fail "the sweep finished before it was killed ($rows rows)"
[ -f killed/summary.json ] && fail "a killed sweep has a summary"
# without --resume the folder is refused (exit 2), and nothing is touched (not even a partial last line)
before=$(cat killed/sweep.csv killed/traces.csv killed/sweep.json | md5sum)
set +e
"$smc" sweep $case_ --samples 60 --seed 2 --out killed --no-figures >/dev/null 2>err.txt
rc=$?
set -e
[ $rc -eq 2 ] || fail "an existing sweep without --resume: exit $rc"
grep -q -- "--resume" err.txt || fail "the refusal does not say --resume: $(cat err.txt)"
[ "$(cat killed/sweep.csv killed/traces.csv killed/sweep.json | md5sum)" = "$before" ] || fail "the refused command touched the files"
# a second sweep into a folder while one runs there is refused
"$smc" sweep $case_ --samples 60 --seed 2 --threads 1 --out killed --resume --no-figures >/dev/null 2>&1 &
first=$!
sleep 0.05
set +e
"$smc" sweep $case_ --samples 60 --seed 2 --out killed --resume --no-figures >/dev/null 2>lock.err
rc=$?
set -e
wait $first
if [ $rc -ne 0 ]; then
  [ $rc -eq 2 ] && grep -q "another smc sweep is running" lock.err || fail "a concurrent sweep: exit $rc ($(cat lock.err))"
fi
cmp full/sweep.csv killed/sweep.csv || fail "the resumed sweep.csv differs from the uninterrupted one"
"$smc" sweep $case_ --samples 60 --seed 2 --threads 2 --out killed --resume --no-figures >/dev/null 2>resume.err
grep -q "samples on disk" resume.err || fail "--resume does not say what it found: $(cat resume.err)"
cmp full/sweep.csv killed/sweep.csv || fail "the resumed sweep.csv differs from the uninterrupted one"
cmp full/traces.csv killed/traces.csv || fail "the resumed traces.csv differs"
$py - <<'PY' || fail "the resumed summary differs"
import json
a, b = (json.load(open(f"{d}/summary.json")) for d in ("full", "killed"))
assert a == b
PY

# 4. SIGINT: exit 130, the finished rows kept, --resume completes it
"$smc" sweep $case_ --samples 60 --seed 2 --threads 1 --out int --no-figures >/dev/null 2>int.err &
pid=$!
for _ in $(seq 1 2000); do
  [ -f int/sweep.csv ] && [ "$(wc -l <int/sweep.csv)" -ge 4 ] && break
  sleep 0.01
done
kill -INT $pid
set +e
wait $pid
rc=$?
set -e
[ $rc -eq 130 ] || fail "SIGINT: exit $rc"
grep -q -- "--resume" int.err || fail "the interrupted sweep does not say --resume: $(cat int.err)"
"$smc" sweep $case_ --samples 60 --seed 2 --out int --resume --no-figures >/dev/null 2>&1
cmp full/sweep.csv int/sweep.csv || fail "the resumed sweep after SIGINT differs"

# 5. a swept parameter: a list (every value meets the same draws) and a range
"$smc" sweep $case_ --samples 3 --seed 1 --set controller.eta=2,5 --set controller.k1=0.8:1.2 --out lists --no-figures \
  >/dev/null 2>&1
$py - <<'PY' || fail "list sweep"
import csv
rows = list(csv.DictReader(open("lists/sweep.csv")))
assert len(rows) == 6, len(rows)
assert [r["controller.eta"] for r in rows] == ["2", "5"] * 3
for n in range(3):  # samples 2n and 2n+1: the same draws, another eta
    a, b = rows[2 * n], rows[2 * n + 1]
    assert a["robot.x0"] == b["robot.x0"] and a["controller.k1"] == b["controller.k1"]
    assert 0.8 <= float(a["controller.k1"]) <= 1.2
    assert a["reaching_time"] != b["reaching_time"]
PY
$py - <<'PY' || fail "summary.json's by_value of the list"
import csv, json
s = json.load(open("lists/summary.json"))
rows = list(csv.DictReader(open("lists/sweep.csv")))
for v in ("2", "5"):
    e = s["by_value"]["controller.eta"][v]
    assert e["robustness"]["completed"]["of"] == 3, e
    mine = sorted(float(r["max_abs_u"]) for r in rows if r["controller.eta"] == v)
    assert e["max_abs_u"]["max"] == mine[-1] and e["max_abs_u"]["median"] == mine[1], (e, mine)
PY
"$smc" run $case_ --sample 3 --seed 1 --set controller.eta=2,5 --set controller.k1=0.8:1.2 --out l3 --no-figures >/dev/null
$py -c "
import csv,json,sys
row=list(csv.DictReader(open('lists/sweep.csv')))[3]; m=json.load(open('l3/metrics.json'))
sys.exit(0 if repr(m['max_abs_u'])==row['max_abs_u'] and m['parameters']['controller.eta']==5 else 1)" \
  || fail "run --sample 3 of the list sweep"

# 6. bad arguments: exit 2, nothing written
bad() {
  set +e
  "$smc" sweep "$@" --out badout --no-figures >/dev/null 2>bad.err
  local rc=$?
  set -e
  [ $rc -eq 2 ] || fail "exit $rc, not 2, for: $* ($(cat bad.err))"
  [ -e badout ] && fail "bad arguments wrote badout: $*"
  true
}
bad $case_ --samples 0
bad $case_ --samples 3 --set controller.eta=5:1
bad $case_ --samples 3 --set controller.etaa=1:2
grep -q "did you mean" bad.err || fail "no suggestion for a mistyped key: $(cat bad.err)"
bad $case_ --samples 3 --set controller.eta=-1:2   # (5.27) needs eta > 0
grep -q "eta" bad.err || fail "the refused range does not name the key"
bad $case_ --samples 3 --set controller.switching=0:1
bad $case_ --samples 3 --set controller.eta=a:b
bad $case_ --samples 3 --resume
bad no-such-case --samples 3
bad wmr-ch4-circle --samples 3   # no uncertainty model, no initial set: every sample the same run
grep -q "nothing to sweep" bad.err || fail "a sweep of nothing: $(cat bad.err)"
bad wmr-ch5-lemniscate-nominal --samples 3 --no-initial-set
set +e
"$smc" run $case_ --set controller.eta=1:2 --out badout >/dev/null 2>bad.err
rc=$?
set -e
[ $rc -eq 2 ] || fail "smc run with a range: exit $rc"
grep -q -- "--sample" bad.err || fail "smc run with a range does not point to --sample: $(cat bad.err)"
# a user's folder is refused
mkdir mine && echo data >mine/notes.txt
set +e
"$smc" sweep $case_ --samples 2 --out mine --no-figures >/dev/null 2>&1
rc=$?
set -e
[ $rc -eq 2 ] || fail "a user's folder: exit $rc"
[ "$(ls mine)" = "notes.txt" ] || fail "a user's folder was written"

# 7. figures
"$smc" sweep $case_ --samples 4 --seed 1 --out fig >/dev/null 2>&1
for f in sweep_reaching_time sweep_error_envelope; do
  [ -s fig/figures/$f.png ] || fail "no figures/$f.png"
done

# 8. the drawn realisations respect the bounds along the run, where the case checks them (<= 0; ch8's
#    check is relative, rounding 2e-16 as for the fixed realisation)
for c in cart-pole grf-interconnected3 ch8-platoon3 wmr-ch5-corner-uncertain; do
  "$smc" sweep $c --samples 3 --seed 4 --out adm-$c --no-figures >/dev/null 2>&1 || fail "sweep $c"
  $py - "$c" <<'PY' || fail "a drawn realisation of $c exceeds its bounds"
import csv, sys
rows = list(csv.DictReader(open(f"adm-{sys.argv[1]}/sweep.csv")))
assert len(rows) == 3 and all(r["status"] == "completed" for r in rows), rows
tol = 1e-15 if sys.argv[1].startswith("ch8") else 0.0  # ch8's psi^a sits on its bound: 2e-16 (docs/sweeps.md)
assert all(float(r["realisation_excess"]) <= tol for r in rows), [r["realisation_excess"] for r in rows]
PY
done

# 9. MPI: 2 ranks give the files of 1 process (when this smc has MPI and mpirun is here)
if command -v mpirun >/dev/null && "$smc" sweep --help | grep -q . && ldd "$smc" | grep -q libmpi; then
  mpirun --allow-run-as-root --oversubscribe -n 2 "$smc" sweep $case_ --samples 6 --seed 11 --threads 1 --out mpi \
    --no-figures >mpi.out 2>mpi.err || fail "mpirun -n 2: $(cat mpi.err)"
  grep -q "2 MPI ranks" mpi.err || fail "the sweep did not run on 2 ranks: $(cat mpi.err)"
  cmp a/sweep.csv mpi/sweep.csv || fail "2 MPI ranks differ from 1 process"
  cmp a/traces.csv mpi/traces.csv || fail "2 MPI ranks: traces differ"
  $py -c "
import json
a,b=(json.load(open(f'{d}/summary.json')) for d in ('a','mpi'))
assert a==b" || fail "2 MPI ranks: summary differs"
  # a lost rank: the job dies; --resume (on one process) completes it, equal to the uninterrupted sweep
  mpirun --allow-run-as-root --oversubscribe -n 2 "$smc" sweep $case_ --samples 60 --seed 2 --threads 1 --out lost \
    --no-figures >/dev/null 2>&1 &
  mpid=$!
  for _ in $(seq 1 3000); do
    [ -f lost/sweep.csv ] && [ "$(wc -l <lost/sweep.csv)" -ge 6 ] && break
    sleep 0.01
  done
  victim=$(pgrep -f "smc sweep $case_ --samples 60 --seed 2 --threads 1 --out lost" | while read -r p; do
    [ "$(cat /proc/$p/environ 2>/dev/null | tr '\0' '\n' | grep -c '^OMPI_COMM_WORLD_RANK=1$')" -eq 1 ] && echo "$p"; done | head -1)
  [ -n "$victim" ] || fail "no rank 1 to kill"
  kill -9 "$victim"
  wait $mpid 2>/dev/null || true
  lost_rows=$(($(wc -l <lost/sweep.csv) - 1))
  [ "$lost_rows" -lt 60 ] || fail "the MPI sweep finished before its rank was killed"
  "$smc" sweep $case_ --samples 60 --seed 2 --threads 2 --out lost --resume --no-figures >/dev/null 2>&1
  cmp full/sweep.csv lost/sweep.csv || fail "the sweep resumed after a lost rank differs"
  echo "mpi: checked"
else
  echo "mpi: this smc has no MPI or there is no mpirun: skipped"
fi
echo "sweep checks passed"
