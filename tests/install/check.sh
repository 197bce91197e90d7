#!/usr/bin/env bash
# The CMake package as a user meets it: install this build into a fresh
# prefix, then build the out-of-tree example examples/pendulum (a plug-in:
# find_package(smc) + smc_add_system) against that prefix alone, and run,
# verify, list the keys of and load from Python that system with the
# installed smc; a plug-in of another smc version is refused.
#   check.sh SOURCE_DIR BUILD_DIR WORK_DIR CXX BUILD_TYPE CXX_FLAGS LINKER_FLAGS
set -euo pipefail
src=$1 build=$2 work=$3 cxx=$4 type=$5 cxxflags=$6 ldflags=$7
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
P=$work/prefix
test -f "$P/lib/cmake/smc/smcConfig.cmake"
test -f "$P/include/smc/design/linear.hpp"
test -f "$P/include/smc/cases/registry.hpp"
"$P/bin/smc" list > /dev/null
# the prefix holds code, its debug information beside it (.debug/)
size=$(du -sm --exclude=.debug "$P" | cut -f1)
echo "installed prefix without .debug: ${size} MB"
if [ "$size" -gt 60 ]; then echo "FAIL: the installed prefix is ${size} MB" >&2; exit 1; fi

start=$(date +%s.%N)
cmake -S "$src/examples/pendulum" -B "$work/example" -G Ninja -DCMAKE_PREFIX_PATH="$P" \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE="$type" -DCMAKE_CXX_FLAGS="$cxxflags" \
  -DCMAKE_MODULE_LINKER_FLAGS="$ldflags" > "$work/configure.log"
# the example sees the installed headers only, never this source tree
if grep -Eq -- "-I$src/(include|cases|build/[^/ ]*/(layers|generated))" "$work/example/build.ninja"; then
  echo "FAIL: the example's build includes the source tree" >&2
  exit 1
fi
cmake --build "$work/example" > "$work/build.log"
plugin=$work/example/pendulum.smc.so
test -f "$plugin"
echo "plug-in configured and built in $(echo "$(date +%s.%N) - $start" | bc) s"
yaml=$src/examples/pendulum/pendulum.yaml

# run: the outputs of a built-in case, the reaching time within ||sigma0||/eta (5.32)
"$P/bin/smc" run "$yaml" --plugin "$plugin" --out "$work/run" --no-figures > "$work/run.log"
test "$(head -1 "$work/run/trajectory.csv")" = "t,theta,omega,u,sigma,Phi,mu"
/usr/bin/python3 - "$work/run/metrics.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
assert m["status"] == "completed", m["status"]
assert m["system"] == "pendulum"
assert m["reaching_time"] is not None and m["reaching_time"] <= m["reaching_bound"], (m["reaching_time"], m["reaching_bound"])
assert all(c["unit"] for c in m["columns"]), m["columns"]
PY
# verify: both conditions proved by the certifier; params lists the plug-in's keys
"$P/bin/smc" --plugin "$plugin" verify "$yaml" --certify --json "$work/verify.json" > "$work/verify.log"
grep -q "2 proved, 0 refuted, 0 undecided" "$work/verify.log"
"$P/bin/smc" params "$yaml" --plugin "$plugin" | grep -q "plant.b0 .*1/s .*nominal friction"
# the search path: SMC_PLUGIN_PATH, and LIBDIR/smc/plugins of the installation
mkdir -p "$work/plugins"
cp "$plugin" "$work/plugins/"
# export: the firmware of the plug-in's law (its FIRMWARE headers), built with
# arm-none-eabi-gcc and replayed in QEMU on a sampled host run's controller
# tape: bit for bit in double
SMC_PLUGIN_PATH=$work/plugins bash "$src/tests/firmware/replay.sh" "$P/bin/smc" "$src" "$work/firmware" "$yaml" \
  double --exact > "$work/firmware.log" 2>&1 || { cat "$work/firmware.log"; exit 1; }
grep -A4 "replayed" "$work/firmware.log"
grep -q "^PASS" "$work/firmware.log"
SMC_PLUGIN_PATH=$work/plugins "$P/bin/smc" list | grep -q "system pendulum"
cp "$plugin" "$P/lib/smc/plugins/"
"$P/bin/smc" params "$yaml" > /dev/null
rm "$P/lib/smc/plugins/pendulum.smc.so"
# without the plug-in the message says how to load one (exit 2)
set +e
"$P/bin/smc" run "$yaml" --out "$work/none" > "$work/none.log" 2>&1
rc=$?
set -e
test "$rc" = 2
grep -q "unknown system 'pendulum'" "$work/none.log"
grep -q -- "--plugin" "$work/none.log"
test ! -e "$work/none"

# a second plug-in registering a name that is taken is refused, naming both files
# (a directory's plug-ins load in the order of their names: copy before pendulum);
# on the search path that is a warning: the other plug-ins and smc's own cases still run
cp "$plugin" "$work/plugins/copy.smc.so"
SMC_PLUGIN_PATH=$work/plugins "$P/bin/smc" list > "$work/dup.log" 2>&1
grep -q "smc: warning: plug-in .*plugins/pendulum.smc.so: system 'pendulum' is registered already (by plug-in .*copy.smc.so)" "$work/dup.log"
grep -q "system pendulum" "$work/dup.log"
# named with --plugin, the same refusal is an error (exit 2)
set +e
"$P/bin/smc" --plugin "$work/plugins/copy.smc.so" --plugin "$plugin" list > "$work/dup2.log" 2>&1
rc=$?
set -e
test "$rc" = 2
grep -q "smc: error: plug-in .*: system 'pendulum' is registered already" "$work/dup2.log"
rm "$work/plugins/copy.smc.so"

# a plug-in built against another smc version is refused before its systems are made
cat > "$work/old.cpp" <<'CPP'
#include <smc/cases/registry.hpp>
extern "C" __attribute__((visibility("default"))) smc::cases::PluginInfo smc_plugin_info() {
  smc::cases::PluginInfo i = smc::cases::this_build_info();
  i.smc_version = "0.0.9";
  return i;
}
static smc::cases::SystemDef never_made() { throw 1; }
SMC_REGISTER_SYSTEM(never_made);
CPP
"$cxx" -std=c++20 -shared -fPIC -I"$P/include" -I/usr/include/eigen3 "$work/old.cpp" -o "$work/old.smc.so" \
  -L"$P/lib" -lsmc_cases -Wl,-rpath,"$P/lib"
set +e
"$P/bin/smc" list --plugin "$work/old.smc.so" > "$work/old.log" 2>&1
rc=$?
set -e
cat "$work/old.log"
test "$rc" = 2
grep -q "built against smc 0.0.9, but this is smc $("$P/bin/smc" --version | cut -d' ' -f2)" "$work/old.log"

# the installed Python module, where Debian's python3 looks under a prefix
mod=$(ls "$P"/lib/python3*/dist-packages/smc.*.so 2>/dev/null || true)
if [ -n "$mod" ]; then
  PYTHONPATH=$(dirname "$mod") /usr/bin/python3 - "$plugin" "$yaml" "$work/old.smc.so" <<'PY'
import sys, smc
assert smc.cases()
assert smc.load_plugin(sys.argv[1]) == ["pendulum"]
r = smc.run(sys.argv[2], {"sim.T": 2.0})
assert r.ok and r.metrics["system"] == "pendulum", r.status
assert r["theta"].shape == r.t.shape and abs(r["theta"][0] - 1.0) < 1e-12
keys = {p["key"]: p for p in smc.params(sys.argv[2])}
assert keys["plant.m"]["unit"] == "kg" and keys["plant.m"]["value"] == 0.2
v = smc.verify(sys.argv[2])
assert [c["verdict"] for c in v] == ["holds", "holds"], v
try:
    smc.load_plugin(sys.argv[3])
    raise SystemExit("FAIL: the plug-in of smc 0.0.9 was loaded")
except smc.InputError as e:
    assert "0.0.9" in str(e), e
print("python module:", smc.__file__, smc.__version__, smc.plugins())
PY
fi
echo "PASS: installed package, out-of-tree plug-in run, verified, exported and loaded from Python"
