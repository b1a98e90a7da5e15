#!/usr/bin/env python3
"""Scan zoo benchmark: graphs/shape.yaml and graphs/paint.yaml, with no flags but the input
mesh, on every mesh in data/ and every variant bench/make_zoo.py makes; one Markdown table.

  python3 bench/make_zoo.py --out out/zoo
  python3 bench/zoo_bench.py --patina build/patina --zoo out/zoo --work out/zoo-runs > out/zoo-table.md

`--reuse` takes the runs already in WORK (each run leaves WORK/MESH/GRAPH/run.json) and runs only
the missing ones: delete a run's folder to run it again.

Each run is `patina run GRAPH --input mesh=FILE --no-cache -q --out DIR`. A run that exits
non-zero (or dies, or times out) is a row with its exit status and the last line of its stderr,
never an abort of the benchmark. Figures are read from DIR/report.json:

  HD       metrics.metrics hausdorff: `max_upper` (certified upper bound) in % of the diagonal
           when the report has it, else the sampled `max_pct_diag` (the column header says which
           kinds occurred: U = certified upper bound, S = sampled)
  R_V      metrics.metrics volume_ratio (output / input volume; "-" when a mesh is open)
  regions  cleanup's regions, and how many still fail R1-R3 (`failing`)
  repairs  load.repairs summary
  charts, L2 / Linf stretch   atlas_metrics.metrics atlas
  PSNR     not measured by the graphs: "-"
  time     wall-clock seconds of the run
"""
import argparse
import json
import os
import subprocess
import sys
import time


def find_max_upper(h):
    """The certified upper bound in % of the diagonal, if the hausdorff block has one."""
    for key in ('max_upper_pct_diag', 'max_upper_pct'):
        if isinstance(h.get(key), (int, float)):
            return h[key]
    u = h.get('max_upper')
    if isinstance(u, dict):
        for key in ('pct_diag', 'max_pct_diag', 'value_pct_diag'):
            if isinstance(u.get(key), (int, float)):
                return u[key]
    if isinstance(u, (int, float)) and isinstance(h.get('diag'), (int, float)) and h['diag'] > 0:
        return 100.0 * u / h['diag']
    return None


def run(patina, graph, mesh, out, timeout, reuse):
    status = os.path.join(out, 'run.json')
    if reuse and os.path.exists(status):
        with open(status) as f:
            st = json.load(f)
        report = None
        if st['code'] == 0 and os.path.exists(os.path.join(out, 'report.json')):
            with open(os.path.join(out, 'report.json')) as f:
                report = json.load(f)
        return st['code'], st['secs'], report, st['last']
    os.makedirs(out, exist_ok=True)
    cmd = [patina, 'run', graph, '--input', 'mesh=' + os.path.abspath(mesh), '--no-cache', '-q', '--out', out]
    t0 = time.monotonic()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        code, err = p.returncode, p.stderr
    except subprocess.TimeoutExpired as e:
        code, err = 'timeout', (e.stderr or b'').decode('utf-8', 'replace') if isinstance(e.stderr, bytes) else (e.stderr or '')
    secs = time.monotonic() - t0
    report = None
    rp = os.path.join(out, 'report.json')
    if code == 0 and os.path.exists(rp):
        with open(rp) as f:
            report = json.load(f)
    last = [l for l in err.strip().splitlines() if l.strip()]
    last = last[-1] if last else ''
    with open(status, 'w') as f:
        json.dump({'code': code, 'secs': secs, 'last': last}, f)
    return code, secs, report, last


def cell(x, fmt='%.4g'):
    return '-' if x is None else (fmt % x if isinstance(x, (int, float)) else str(x))


def short(msg, n=110):
    msg = msg.replace('|', '/').strip()
    return msg if len(msg) <= n else msg[:n - 3] + '...'


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--patina', default=os.path.join(root, 'build', 'patina'))
    ap.add_argument('--data', default=os.path.join(root, 'data'))
    ap.add_argument('--zoo', default='out/zoo')
    ap.add_argument('--work', default='out/zoo-runs')
    ap.add_argument('--graphs', default='shape,paint')
    ap.add_argument('--only', default='', help='comma-separated substrings: run only meshes whose name has one')
    ap.add_argument('--timeout', type=float, default=900)
    ap.add_argument('--reuse', action='store_true',
                    help='take a run from WORK/MESH/GRAPH/run.json when it is there (re-run only what is missing)')
    args = ap.parse_args()
    meshes = [os.path.join(args.data, f) for f in sorted(os.listdir(args.data)) if f.endswith(('.obj', '.ply'))]
    if os.path.isdir(args.zoo):
        meshes += [os.path.join(args.zoo, f) for f in sorted(os.listdir(args.zoo)) if f.endswith('.obj')]
    if args.only:
        keys = args.only.split(',')
        meshes = [m for m in meshes if any(k in os.path.basename(m) for k in keys)]
    graphs = args.graphs.split(',')
    rows = []
    kinds = set()
    for mesh in meshes:
        name = os.path.splitext(os.path.basename(mesh))[0]
        row = {'mesh': name}
        for g in graphs:
            code, secs, rep, last = run(args.patina, os.path.join(root, 'graphs', g + '.yaml'), mesh,
                                        os.path.join(args.work, name, g), args.timeout, args.reuse)
            row[g] = {'code': code, 'secs': secs, 'last': last}
            if rep:
                m = rep.get('metrics', {})
                rp = m.get('load.repairs', {})
                row[g]['repairs'] = rp.get('summary')
                if g == 'shape':
                    mm = m.get('metrics.metrics', {})
                    h = mm.get('hausdorff', {})
                    up = find_max_upper(h)
                    if up is not None:
                        row[g]['hd'], row[g]['hd_kind'] = up, 'U'
                    else:
                        row[g]['hd'], row[g]['hd_kind'] = h.get('max_pct_diag'), 'S'
                    kinds.add(row[g]['hd_kind'])
                    row[g]['rv'] = mm.get('volume_ratio')
                    cr = m.get('clean.report', {})
                    row[g]['regions'] = cr.get('regions')
                    row[g]['failing'] = cr.get('failing')
                if g == 'paint':
                    a = m.get('atlas_metrics.metrics', {}).get('atlas', {})
                    row[g]['charts'] = a.get('charts')
                    row[g]['l2'] = a.get('l2_stretch')
                    row[g]['linf'] = a.get('linf_stretch')
            print('zoo: %s %s: %s (%.1f s)' % (name, g, code, secs), file=sys.stderr)
        rows.append(row)
    kind = '+'.join(sorted(kinds)) or 'S'
    print('| mesh | shape | HD %% diag (%s) | R_V | regions (failing) | shape s | paint | charts | L2 / Linf stretch | PSNR | paint s | repairs |' % kind)
    print('|---|---|---:|---:|---:|---:|---|---:|---:|---|---:|---|')
    failures = []
    for r in rows:
        s, p = r.get('shape', {}), r.get('paint', {})

        def ok(x):
            return 'ok' if x.get('code') == 0 else ('fail (%s)' % x.get('code') if x else '-')
        for g, x in (('shape', s), ('paint', p)):
            if x and x.get('code') != 0:
                failures.append('%s %s: %s' % (r['mesh'], g, short(x.get('last', ''), 300)))
        rep = s.get('repairs') or p.get('repairs') or '-'
        print('| %s | %s | %s | %s | %s | %s | %s | %s | %s | - | %s | %s |' % (
            r['mesh'], ok(s), cell(s.get('hd')), cell(s.get('rv'), '%.5f'),
            '%s (%s)' % (cell(s.get('regions'), '%d'), cell(s.get('failing'), '%d')) if 'regions' in s else '-',
            cell(s.get('secs'), '%.1f') if s else '-', ok(p), cell(p.get('charts'), '%d'),
            ('%.3f / %.3f' % (p['l2'], p['linf'])) if p.get('l2') is not None else '-',
            cell(p.get('secs'), '%.1f') if p else '-', short(rep)))
    if failures:
        print('\nFailures (last line of stderr):\n')
        for f in failures:
            print('- ' + f)


if __name__ == '__main__':
    main()
