#!/usr/bin/env python3
"""Compare an RTKLIB-format .pos file (ECEF x/y/z, as rnx2rtkp -e or gssrtk solve write) with a
truth CSV (gps_week,tow_s,x,y,z). Epochs are matched by time rounded to 1 ms. Prints one line:
epochs matched, fix rate (Q=1 share of truth epochs), 3-D, horizontal and vertical RMS [m] of all
solutions and of the fixed ones.  usage: sim_pos_vs_truth.py out.pos truth.csv [--markdown NAME]"""
import math
import sys
import calendar


def read_truth(path):
    t = {}
    for line in open(path):
        if not line.strip() or line.startswith('#'):
            continue
        w, tow, x, y, z = line.split(',')[:5]
        key = round((int(w) * 604800 + float(tow)) * 1000)
        t[key] = (float(x), float(y), float(z))
    return t


def read_pos(path):
    sols = []
    for line in open(path):
        if line.startswith('%') or not line.strip():
            continue
        f = line.split()
        if '/' in f[0]:  # yyyy/mm/dd hh:mm:ss.sss
            y, mo, d = map(int, f[0].split('/'))
            hh, mm, ss = f[1].split(':')
            secs = calendar.timegm((y, mo, d, int(hh), int(mm), 0)) + float(ss) - calendar.timegm((1980, 1, 6, 0, 0, 0))
            x, yv, z, q = float(f[2]), float(f[3]), float(f[4]), int(f[5])
        else:  # week tow
            secs = int(f[0]) * 604800 + float(f[1])
            x, yv, z, q = float(f[2]), float(f[3]), float(f[4]), int(f[5])
        sols.append((round(secs * 1000), (x, yv, z), q))
    return sols


def enu(ref, d):
    x, y, z = ref
    lon = math.atan2(y, x)
    p = math.hypot(x, y)
    lat = math.atan2(z, p * (1 - 6.69437999014e-3))  # first guess is enough for the rotation
    sl, cl, so, co = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
    e = -so * d[0] + co * d[1]
    n = -sl * co * d[0] - sl * so * d[1] + cl * d[2]
    u = cl * co * d[0] + cl * so * d[1] + sl * d[2]
    return e, n, u


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    truth = read_truth(sys.argv[2])
    sols = read_pos(sys.argv[1])
    name = sys.argv[4] if len(sys.argv) > 4 and sys.argv[3] == '--markdown' else None
    acc = {'all': [0, 0.0, 0.0, 0.0], 'fix': [0, 0.0, 0.0, 0.0]}
    worst_fix = 0.0
    for key, p, q in sols:
        tp = truth.get(key)
        if tp is None:
            continue
        d = (p[0] - tp[0], p[1] - tp[1], p[2] - tp[2])
        e, n, u = enu(tp, d)
        for k in (['all', 'fix'] if q == 1 else ['all']):
            a = acc[k]
            a[0] += 1
            a[1] += e * e + n * n + u * u
            a[2] += e * e + n * n
            a[3] += u * u
        if q == 1:
            worst_fix = max(worst_fix, math.sqrt(e * e + n * n + u * u))
    def rms(k, i):
        a = acc[k]
        return math.sqrt(a[i] / a[0]) if a[0] else float('nan')
    # Denominator: truth epochs on the solution's epoch grid (a 10 Hz truth for a 1 Hz solution).
    keys = sorted(k for k, _, _ in sols)
    steps = [b - a for a, b in zip(keys, keys[1:]) if b > a]
    step = min(steps) if steps else 1
    n_truth = sum(1 for k in truth if k % step == 0) if step > 1 else len(truth)
    fix = acc['fix'][0] / n_truth if n_truth else 0.0
    if name:
        print(f"| {name} | {acc['all'][0]}/{n_truth} | {100 * fix:.1f}% | {rms('all', 1):.3f} | {rms('all', 2):.3f} | "
              f"{rms('all', 3):.3f} | {rms('fix', 1):.3f} | {worst_fix:.3f} |")
    else:
        print(f"matched {acc['all'][0]}/{n_truth} fix {100 * fix:.1f}% rms3d {rms('all', 1):.3f} "
              f"h {rms('all', 2):.3f} v {rms('all', 3):.3f} fixed-rms3d {rms('fix', 1):.3f} worst-fix {worst_fix:.3f}")
    return 0


if __name__ == '__main__':
    sys.exit(main())
