#!/usr/bin/env python3
"""Side-by-side contact suite: Arachis against LIGGGHTS 3.8 on the same inputs.

Single contacts (sphere-plane and sphere-sphere impacts over angles and restitutions, type A
rolling on a plane) run in Arachis through `examples/contact_suite.rs` and in LIGGGHTS through a
deck written here; the drum bed (`--drum`) runs the anchor drum over a grid of restitution,
friction, rolling friction and speed in both codes and compares the mean torque about the axis
and the bed's dynamic angle. Prints one markdown table per family, both results and the
difference. Called by bench/contacts_vs_liggghts.sh, which builds Arachis first.

Like with like: LIGGGHTS's `rolling_friction cdt` takes R_i R_j / (R_i + R_j) as the lever
between two spheres (R / 2 for equal spheres) and R_i at walls, where Arachis's type A takes
R_i - delta / 2 at both; the drum therefore gives LIGGGHTS the mesh an atom type of its own and
sets its particle-particle coefficient to twice Arachis's, so that both torques mean the same.
"""
import argparse
import base64
import math
import os
import re
import struct
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SUITE = os.path.join(ROOT, "target", os.environ.get("PROFILE_DIR", "release"), "examples", "contact_suite")
ARACHIS = os.path.join(ROOT, "target", os.environ.get("PROFILE_DIR", "release"), "arachis")

# The glass-like sphere of the contact-fidelity issue: R 5 mm, E 48 GPa, nu 0.2, rho 2800.
GLASS = dict(radius=5e-3, young=4.8e10, poisson=0.2, density=2800.0)


def run(cmd, cwd=None):
    out = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, errors="replace")
    if out.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{out.stdout[-2000:]}\n{out.stderr[-2000:]}")
    return out.stdout


def fields(text):
    return {k: float(v) for k, v in re.findall(r"(\w+)=([-+0-9.eE]+)", text)}


def arachis_single(mode, p):
    cmd = [SUITE, mode]
    for k, v in p.items():
        cmd += [f"--{k.replace('_', '-')}", str(v)]
    return fields(run(cmd))


LIGGGHTS_HEAD = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
hard_particles yes
region reg block -{L} {L} -{L} {L} -{L} {L} units box
create_box 1 reg
neighbor {skin} bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {young}
fix m2 all property/global poissonsRatio peratomtype {poisson}
fix m3 all property/global coefficientRestitution peratomtypepair 1 {restitution}
fix m4 all property/global coefficientFriction peratomtypepair 1 {friction}
fix m5 all property/global coefficientRollingFriction peratomtypepair 1 {rolling}
pair_style gran model hertz tangential history {roll_model}
pair_coeff * *
timestep {step}
"""


def liggghts(deck, work):
    path = os.path.join(work, "in.case")
    with open(path, "w") as f:
        f.write(deck)
    return run(["liggghts", "-in", "in.case", "-log", "log.case"], cwd=work)


def liggghts_impact(p, target, speed, angle, work):
    r = p["radius"]
    th = math.radians(angle)
    vx, vz = speed * math.sin(th), -speed * math.cos(th)
    gap = 1e-4 * r
    contact_steps = 3 * hertz_duration(p, speed * math.cos(th), target) / p["step"]
    deck = LIGGGHTS_HEAD.format(
        L=20 * r, skin=0.2 * r, roll_model="", rolling=0.0, **p)
    if target == "plane":
        deck += f"fix wall all wall/gran model hertz tangential history primitive type 1 zplane 0.0\n"
        deck += f"create_atoms 1 single 0 0 {r + gap} units box\n"
    else:
        deck += f"create_atoms 1 single 0 0 {2 * r + gap} units box\n"
        deck += "create_atoms 1 single 0 0 0 units box\n"
    deck += f"set group all diameter {2 * r} density {p['density']}\n"
    deck += f"set atom 1 vx {vx} vy 0 vz {vz}\n"
    deck += """fix integr all nve/sphere
variable vx equal vx[1]
variable vz equal vz[1]
variable wy equal omegay[1]
thermo_style custom step atoms
thermo 100000000
"""
    deck += f"run {int(contact_steps)}\n"
    deck += f'print "RESULT vt=${{vx}} vn=${{vz}} wy=${{wy}}"\n'
    f = fields(liggghts(deck, work).split("RESULT")[-1])
    return {"vt": f["vt"], "vn": f["vn"], "spinR": f["wy"] * r}


def hertz_duration(p, vn, target):
    """Duration of an elastic Hertz impact, s (an upper bound for a damped one)."""
    r = p["radius"]
    m = p["density"] * 4 / 3 * math.pi * r ** 3
    e_star = p["young"] / (2 * (1 - p["poisson"] ** 2))
    r_eff, m_eff = (r, m) if target == "plane" else (r / 2, m / 2)
    return 2.87 * (m_eff ** 2 / (r_eff * e_star ** 2 * max(vn, 1e-6))) ** 0.2


def liggghts_roll(p, mu_r, speed, time, work):
    r = p["radius"]
    g = 9.81
    m = p["density"] * 4 / 3 * math.pi * r ** 3
    e_star = p["young"] / (2 * (1 - p["poisson"] ** 2))
    d = (3 * m * g / (4 * e_star * math.sqrt(r))) ** (2 / 3)
    steps = int(time / p["step"])
    every = max(steps // 200, 1)
    deck = LIGGGHTS_HEAD.format(
        L=max(20 * r, 2 * speed * time + 4 * r), skin=0.2 * r,
        roll_model="rolling_friction cdt", rolling=mu_r, **p)
    deck += ("fix wall all wall/gran model hertz tangential history rolling_friction cdt "
             "primitive type 1 zplane 0.0\n")
    deck += f"create_atoms 1 single 0 0 {r - d} units box\n"
    deck += f"set group all diameter {2 * r} density {p['density']}\n"
    # LIGGGHTS 3.8's `set` cannot give a spin: the sphere starts sliding, friction brings it
    # to rolling within v / (3.5 mu g) (6 ms here), and the fit starts after three times that.
    deck += f"set atom 1 vx {speed} vy 0 vz 0\n"
    deck += f"""fix integr all nve/sphere
fix grav all gravity {g} vector 0.0 0.0 -1.0
variable t equal time
variable vx equal vx[1]
fix pr all print {every} "${{t}} ${{vx}}" file roll.txt screen no
thermo 100000000
run {steps}
"""
    liggghts(deck, work)
    settle = 3 * speed / (3.5 * p["friction"] * g)
    rows = [tuple(map(float, l.split())) for l in open(os.path.join(work, "roll.txt"))
            if l[0] not in "#"]
    rows = [(t, v) for t, v in rows if t >= settle]
    n = len(rows)
    mt = sum(t for t, _ in rows) / n
    mv = sum(v for _, v in rows) / n
    num = sum((t - mt) * (v - mv) for t, v in rows)
    den = sum((t - mt) ** 2 for t, _ in rows)
    return {"decel": -num / den}


def pct(a, b):
    """Difference of magnitudes, a against b, in per cent."""
    return f"{100 * (abs(a) - abs(b)) / abs(b):+.1f} %" if b != 0 else "-"


def single_contacts(work):
    print("### Single contacts (glass-like sphere: R 5 mm, E 48 GPa, nu 0.2, rho 2800, "
          "3.9 m/s, step 1e-8 s, no gravity)\n")
    print("Each cell: Arachis / LIGGGHTS. vt, vn: the striker's tangential and normal velocity "
          "after the contact (m/s, normal positive away from the target); spin R: its spin times "
          "its radius (m/s); Jt / mu Jn: its friction impulse over mu times its normal impulse "
          "(Coulomb with friction on the compressive normal force gives at least 1, and at most "
          "the ratio of mu integral |Fn| dt to mu Jn, which is about 1.06 at e 0.38, 1.03 at 0.5 "
          "and 1.00 at 0.9 here).\n")
    print("| target, e, angle from normal, regime | vt | vn | spin R | Jt / mu Jn | "
          "largest difference |")
    print("|---|---|---|---|---|---|")
    for target in ["plane", "sphere"]:
        for e in [0.38, 0.5, 0.9]:
            for angle in [30.0, 60.0, 75.0]:
                p = dict(GLASS, restitution=e, friction=0.35, step=1e-8)
                a = arachis_single("impact", dict(p, target=target, speed=3.9, angle=angle))
                l = liggghts_impact(p, target, 3.9, angle, work)
                th = math.radians(angle)
                vn0, vt0 = 3.9 * math.cos(th), 3.9 * math.sin(th)
                ratio = {k: (vt0 - r["vt"]) / (p["friction"] * (vn0 + r["vn"]))
                         for k, r in (("a", a), ("l", l))}
                # Gross sliding throughout when tan(angle) > 3.5 mu (1 + e), for the plane and
                # for an equal free sphere alike.
                sliding = "sliding" if math.tan(th) > 3.5 * p["friction"] * (1 + e) else "stick-slip"
                worst = max(abs(a[q] - l[q]) / abs(l[q]) for q in ["vt", "vn", "spinR"])
                cells = " | ".join(f"{a[q]:.4f} / {l[q]:.4f}" for q in ["vt", "vn", "spinR"])
                print(f"| {target}, {e}, {angle:.0f} deg, {sliding} | {cells} | "
                      f"{ratio['a']:.3f} / {ratio['l']:.3f} | {100 * worst:.1f} % |", flush=True)
    print()
    print("### Type A rolling friction on a plane (R 5 mm glass from 0.1 m/s, step 2e-7 s, "
          "fitted over half the stopping time)\n")
    print("| mu_r | Arachis decel, m/s^2 | LIGGGHTS decel | closed form (5/7) mu_r g | Arachis - LIGGGHTS |")
    print("|---|---|---|---|---|")
    for mu_r in [0.05, 0.1, 0.3]:
        p = dict(GLASS, restitution=0.5, friction=0.5, step=2e-7)
        cf = 5 / 7 * mu_r * 9.81
        # Sliding phase of the LIGGGHTS start (see liggghts_roll), then half the stopping time.
        time = 3 * 0.1 / (3.5 * 0.5 * 9.81) + 0.5 * (5 / 7 * 0.1) / cf
        a = arachis_single("roll", dict(p, rolling_friction=mu_r, speed=0.1, time=time))
        l = liggghts_roll(p, mu_r, 0.1, time, work)
        print(f"| {mu_r} | {a['decel']:.4f} | {l['decel']:.4f} | {cf:.4f} | "
              f"{pct(a['decel'], l['decel'])} |")
    print()


DRUM_CASES = [
    # (restitution, friction, rolling friction sphere-sphere, rolling friction sphere-wall, rpm)
    (0.5, 0.5, 0.0, 0.0, 60.0),
    (0.9, 0.3, 0.0, 0.0, 30.0),
    (0.9, 0.3, 0.1, 0.0, 30.0),
    (0.9, 0.3, 0.1, 0.1, 30.0),
    (0.38, 0.42, 0.0, 0.0, 60.0),
    (0.38, 0.42, 0.33, 0.0, 60.0),
]
SNAPSHOT_EVERY = 0.1


def drum_window(rpm):
    """Settle 0.2 s, spin up 0.5 s, then average over whole revolutions (one at 60 rpm)."""
    return 0.7, 0.7 + 60.0 / rpm


def vtu_points(path):
    text = open(path).read()
    block = re.search(r"<Points>\s*<DataArray[^>]*>([^<]+)</DataArray>", text).group(1)
    raw = base64.b64decode(block.strip())
    n = struct.unpack("<Q", raw[:8])[0] // 8
    vals = struct.unpack(f"<{n}d", raw[8:8 + 8 * n])
    return [vals[i:i + 3] for i in range(0, n, 3)]


def dynamic_angle(points):
    """Angle of the bed's free surface in the x-z plane, degrees: the top sphere of each 3 mm
    x-bin over the middle 60 % of the bed's width, and a least-squares line through them."""
    xs = [p[0] for p in points]
    lo, hi = min(xs), max(xs)
    width = hi - lo
    bins = {}
    for x, _, z in points:
        if lo + 0.2 * width <= x <= hi - 0.2 * width:
            k = int((x - lo) / 0.003)
            if k not in bins or z > bins[k][1]:
                bins[k] = (x, z)
    pts = list(bins.values())
    n = len(pts)
    mx = sum(p[0] for p in pts) / n
    mz = sum(p[1] for p in pts) / n
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    sxz = sum((p[0] - mx) * (p[1] - mz) for p in pts)
    return math.degrees(math.atan(abs(sxz / sxx)))


def mean(v):
    return sum(v) / len(v)


def arachis_drum(case, work):
    e, mu, mr_pp, mr_pw, rpm = case
    t0, t1 = drum_window(rpm)
    out = os.path.join(work, "a_" + "_".join(map(str, case)))
    # The drum gets a material of its own (the particles' properties), so that the
    # sphere-wall rolling friction can differ from the sphere-sphere one.
    materials = ("[(name: \"glass\", density: 2500.0, shear_modulus: 3.846153846153846e6, "
                 "poisson: 0.3), (name: \"wall\", density: 2500.0, "
                 "shear_modulus: 3.846153846153846e6, poisson: 0.3)]")
    interactions = (f"[(materials: (\"glass\", \"glass\"), restitution: {e}, friction: {mu}, "
                    f"rolling_friction: {mr_pp}), (materials: (\"glass\", \"wall\"), "
                    f"restitution: {e}, friction: {mu}, rolling_friction: {mr_pw})]")
    return subprocess.Popen(
        [ARACHIS, "run", os.path.join(ROOT, "examples/scenarios/drum.ron"), "--out", out,
         "--quiet", "--set", f"materials={materials}", "--set", f"interactions={interactions}",
         "--set", "machine.parts.0.material=\"wall\"",
         "--set", f"machine.parts.0.drive.rpm={rpm}",
         "--set", f"machine.window=({t0}, {t1})", "--set", f"duration={t1}",
         "--set", f"output=(series_every: 0.01, snapshot_every: {SNAPSHOT_EVERY})"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, errors="replace",
        env=dict(os.environ, RAYON_NUM_THREADS="1")), out


def arachis_drum_result(out, rpm):
    t0, t1 = drum_window(rpm)
    torque = None
    for line in open(os.path.join(out, "parts_summary.csv")):
        cells = line.strip().split(",")
        if cells[:2] == ["drum", "torque"]:
            torque = float(cells[2])
    angles = []
    for f in os.listdir(out):
        m = re.fullmatch(r"particles_(\d+)\.vtu", f)
        if m and t0 - 1e-9 < int(m.group(1)) * SNAPSHOT_EVERY < t1 + 1e-9:
            angles.append(dynamic_angle(vtu_points(os.path.join(out, f))))
    return torque, mean(angles)


def liggghts_drum(case, anchor, work):
    e, mu, mr_pp, mr_pw, rpm = case
    t0, t1 = drum_window(rpm)
    d = os.path.join(work, "l_" + "_".join(map(str, case)))
    os.makedirs(d, exist_ok=True)
    run(["python3", os.path.join(anchor, "mkdrum.py")], cwd=d)
    deck = open(os.path.join(anchor, "drum.in")).read().split("fix rot all move/mesh")[0]
    # The mesh gets atom type 2 (the particles' properties) so that sphere-wall rolling
    # friction can differ; cdt's sphere-sphere lever is R/2 where Arachis's is R, hence 2 mu_r.
    deck = deck.replace("create_box 1 reg", "create_box 2 reg")
    deck = re.sub(r"youngsModulus peratomtype .*", "youngsModulus peratomtype 1.0e7 1.0e7", deck)
    deck = re.sub(r"poissonsRatio peratomtype .*", "poissonsRatio peratomtype 0.3 0.3", deck)
    deck = re.sub(r"coefficientRestitution peratomtypepair 1 .*",
                  f"coefficientRestitution peratomtypepair 2 {e} {e} {e} {e}", deck)
    deck = re.sub(r"coefficientFriction peratomtypepair 1 .*",
                  f"coefficientFriction peratomtypepair 2 {mu} {mu} {mu} {mu}\n"
                  f"fix m5 all property/global coefficientRollingFriction peratomtypepair 2 "
                  f"{2 * mr_pp} {mr_pw} {mr_pw} {mr_pw}", deck)
    roll = " rolling_friction cdt" if mr_pp > 0 or mr_pw > 0 else ""
    deck = deck.replace("pair_style gran model hertz tangential history",
                        "pair_style gran model hertz tangential history" + roll)
    deck = deck.replace("type 1 reference_point", "type 2 reference_point")
    deck = deck.replace("fix walls all wall/gran model hertz tangential history",
                        "fix walls all wall/gran model hertz tangential history" + roll)
    dt = 1e-5
    n_spin = int(round((t0 - 0.2) / dt))
    n_avg = int(round((t1 - t0) / dt))
    every = int(round(SNAPSHOT_EVERY / dt))
    deck += f"fix rot all move/mesh mesh cad rotate origin 0 0 0 axis 0 1 0 period {60.0 / rpm}\n"
    deck += f"run {n_spin}\n"
    # Every step's torque about the axis; averaged here (ave/time's own windows must end on
    # multiples of their length).
    deck += "fix tq all ave/time 1 1 1 f_cad[5] file torque_steps.txt\n"
    deck += f"dump d all custom {every} dump.*.txt id x y z\n"
    deck += f"run {n_avg}\n"
    with open(os.path.join(d, "in.drum"), "w") as f:
        f.write(deck)
    return subprocess.Popen(["liggghts", "-in", "in.drum", "-log", "log.drum"], cwd=d,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            errors="replace"), d


def liggghts_drum_result(d):
    torque = mean([float(l.split()[1]) for l in open(os.path.join(d, "torque_steps.txt"))
                   if l.strip() and not l.startswith("#")])
    angles = []
    for f in os.listdir(d):
        if f.startswith("dump."):
            lines = open(os.path.join(d, f)).read().split("ITEM: ATOMS")[1].strip().split("\n")
            angles.append(dynamic_angle([tuple(map(float, l.split()[1:4])) for l in lines[1:]]))
    return torque, mean(angles)


def wait(proc, what):
    _, err = proc.communicate()
    if proc.returncode != 0:
        sys.exit(f"{what} failed:\n{err[-2000:]}")


def drums(anchor, work, only):
    print("### Drum bed (the anchor drum: 7 227 spheres of 3 mm, R 50 mm; mean torque about "
          "the axis over whole revolutions after 0.5 s of turning; dynamic angle of the free "
          "surface over the same window; one thread or process each, both codes at once)\n")
    print("| e | mu | mu_r sphere-sphere | mu_r sphere-wall | rpm | torque, N m: Arachis / "
          "LIGGGHTS | difference | dynamic angle, deg: Arachis / LIGGGHTS |")
    print("|---|---|---|---|---|---|---|---|")
    for k, case in enumerate(DRUM_CASES, 1):
        if only and k not in only:
            continue
        lp, ld = liggghts_drum(case, anchor, work)
        ap, ao = arachis_drum(case, work)
        wait(ap, "Arachis drum")
        wait(lp, "LIGGGHTS drum")
        at, aa = arachis_drum_result(ao, case[4])
        lt, la = liggghts_drum_result(ld)
        e, mu, mr_pp, mr_pw, rpm = case
        print(f"| {e} | {mu} | {mr_pp} | {mr_pw} | {rpm:.0f} | {at:.5f} / {lt:.5f} | "
              f"{pct(at, lt)} | {aa:.1f} / {la:.1f} |", flush=True)
    print()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--anchor", default=os.path.join(ROOT, "bench", "liggghts"))
    ap.add_argument("--drum", action="store_true", help="also run the drum grid (about an hour)")
    ap.add_argument("--only-drum", action="store_true", help="run the drum grid only")
    ap.add_argument("--drum-cases", default="",
                    help="comma-separated 1-based rows of the drum grid to run (default: all)")
    args = ap.parse_args()
    only = {int(k) for k in args.drum_cases.split(",") if k}
    with tempfile.TemporaryDirectory() as work:
        if not args.only_drum:
            single_contacts(work)
        if args.drum or args.only_drum:
            drums(os.path.abspath(args.anchor), work, only)


if __name__ == "__main__":
    main()
