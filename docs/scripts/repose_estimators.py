#!/usr/bin/env python3
"""Angle of a repose pile read three independent ways, from a particle snapshot (.vtu).

An independent check of the estimator in src/experiments/repose.rs (`pile_profile`), and a
measure of how much the angle depends on how it is read:

1. rings: the estimator of Arachis re-implemented (the highest sphere top in 5 mm rings of
   each quadrant, out to the toe; a straight line through the tops between 20 and 80 % of
   the peak height), and the same with the bands 10-90 % and 30-70 %;
2. silhouette: what a photograph from the side shows, as the paper measured its angle: the
   pile's outline seen along x and along z (the highest sphere top in 5 mm columns of the
   projection), each side of the four fitted between 20 and 80 % of the peak;
3. cone: the angle of the cone of the pile's volume, tan a = 3 V / (pi R^3) with the pile's
   volume V under the ring tops and R the radius of its base (the mean toe), a reading that
   uses no slope fit at all.

Usage: python3 docs/scripts/repose_estimators.py DIR [DIR ...]
(each DIR a repose run directory; its highest-numbered particles_*.vtu is read, and of a
lifted tube only the spheres below its rim). Needs meshio (pip install meshio).
"""
import glob
import math
import re
import sys

import meshio
import numpy as np

RING = 5e-3


def last_snapshot(d):
    files = glob.glob(f"{d}/**/particles_*.vtu", recursive=True)
    if not files:
        sys.exit(f"error: {d}: no particles_*.vtu")
    return max(files, key=lambda f: int(re.findall(r"(\d+)", f)[-1]))


def spheres(path):
    m = meshio.read(path)
    p = m.points
    r = None
    for k in ("radius", "Radius"):
        if k in m.point_data:
            r = np.asarray(m.point_data[k]).reshape(-1)
    if r is None:
        sys.exit(f"error: {path}: no radius field (has {list(m.point_data)})")
    return p, r


def fit(points, peak, lo, hi):
    pts = [(x, h) for x, h in points if lo * peak <= h <= hi * peak]
    if len(pts) < 3:
        return float("nan")
    x = np.array([a for a, _ in pts])
    y = np.array([b for _, b in pts])
    slope = np.polyfit(x, y, 1)[0]
    return math.degrees(math.atan(-slope))


def to_toe(tops):
    out = []
    for k, h in enumerate(tops):
        if h == 0.0:
            break
        out.append(((k + 0.5) * RING, h))
    return out


def rings(p, r):
    d = np.hypot(p[:, 0], p[:, 2])
    az = np.mod(np.arctan2(p[:, 2], p[:, 0]), 2 * math.pi)
    q = (((az + math.pi / 4) / (math.pi / 2)).astype(int)) % 4
    k = (d / RING).astype(int)
    n = k.max() + 1
    tops = np.zeros((n, 4))
    np.maximum.at(tops, (k, q), p[:, 1] + r)
    return tops


def silhouette(p, r):
    """Outlines seen along z (coordinate x) and along x (coordinate z): four sides."""
    sides = []
    for axis in (0, 2):
        c = p[:, axis]
        for sign in (1, -1):
            s = sign * c
            sel = s >= 0
            k = (s[sel] / RING).astype(int)
            tops = np.zeros(k.max() + 1)
            np.maximum.at(tops, k, (p[:, 1] + r)[sel])
            sides.append(to_toe(tops))
    return sides


def main():
    for d in sys.argv[1:]:
        path = last_snapshot(d)
        p, r = spheres(path)
        # A lifted tube (its parts_*.vtu of the same snapshot): the pile is below its rim.
        tube = path.replace("particles_", "parts_")
        try:
            rim = meshio.read(tube).points[:, 1].min()
        except OSError:
            rim = 0.0
        if rim > 1e-3:
            keep = p[:, 1] + r < rim
            p, r = p[keep], r[keep]
        tops = rings(p, r)
        peak = tops.max()
        quads = [to_toe(tops[:, q]) for q in range(4)]
        row = {}
        for lo, hi in ((0.2, 0.8), (0.1, 0.9), (0.3, 0.7)):
            a = [fit(qd, peak, lo, hi) for qd in quads]
            row[f"rings {lo:.0%}-{hi:.0%}"] = (np.nanmean(a), a)
        sil = silhouette(p, r)
        a = [fit(s, peak, 0.2, 0.8) for s in sil]
        row["silhouette 20%-80%"] = (np.nanmean(a), a)
        # Cone: volume under the ring tops (annulus areas, quadrant by quadrant), base radius
        # the mean toe.
        vol, toes = 0.0, []
        for qd in quads:
            toes.append(len(qd) * RING)
            for x, h in qd:
                vol += 0.25 * math.pi * ((x + 0.5 * RING) ** 2 - (x - 0.5 * RING) ** 2) * h
        big_r = float(np.mean(toes))
        cone = math.degrees(math.atan(3 * vol / (math.pi * big_r**3)))
        print(f"{path}: peak {peak * 1e3:.1f} mm, {len(p)} spheres")
        for name, (mean, each) in row.items():
            print(f"  {name:20s} {mean:6.2f}°  ({', '.join(f'{x:.1f}' for x in each)})")
        print(f"  {'cone of the volume':20s} {cone:6.2f}°  (V {vol * 1e6:.0f} cm³, base radius {big_r * 1e3:.0f} mm)")


if __name__ == "__main__":
    main()
