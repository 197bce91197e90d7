#!/usr/bin/python3
"""Store the regression baseline of every built-in case: metrics and sampled
trajectory rows from `smc run`, and the verdicts of `smc verify`.

    tools/regression_baseline.py SMC_BINARY OUT_DIR

Written once from a trusted build (the one before a refactor); the test
`test_regression` compares every later build against it (1e-12 relative).
"""
import json, os, subprocess, sys, tempfile

smc, out = sys.argv[1], sys.argv[2]
os.makedirs(out, exist_ok=True)
cases = [l.split()[0] for l in subprocess.run([smc, 'list'], capture_output=True, text=True, check=True).stdout.splitlines()]
volatile = {'wall_seconds'}
for c in cases:
    with tempfile.TemporaryDirectory() as d:
        run = subprocess.run([smc, 'run', c, '--no-figures', '--out', d + '/r'], capture_output=True, text=True)
        with open(d + '/r/trajectory.csv') as f:
            header = f.readline().strip().split(',')
            rows = [[float(x) for x in l.split(',')] for l in f]
        mf = d + '/r/metrics.json' if os.path.exists(d + '/r/metrics.json') else d + '/r/failure.json'
        with open(mf) as f:
            metrics = {k: v for k, v in json.load(f).items() if k not in volatile}
        n = len(rows)
        idx = sorted(set([0, n - 1] + [round(i * (n - 1) / 24) for i in range(25)]))
        vr = subprocess.run([smc, 'verify', c, '--json', d + '/v.json'], capture_output=True, text=True)
        verify = None
        if os.path.exists(d + '/v.json'):
            with open(d + '/v.json') as f:
                v = json.load(f)
            verify = [{'id': x['id'], 'verdict': x['verdict'], 'margin': x['margin']} for x in v['conditions']]
        base = {'case': c, 'exit': run.returncode, 'rows': n, 'columns': header,
                'samples': {str(i): rows[i] for i in idx}, 'metrics': metrics,
                'verify_exit': vr.returncode, 'verify': verify}
    with open(os.path.join(out, c + '.json'), 'w') as f:
        json.dump(base, f, indent=1)
    print(c, run.returncode, n, 'verify', vr.returncode)
