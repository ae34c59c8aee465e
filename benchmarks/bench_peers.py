"""wetdem side by side with YADE and LIGGGHTS on the same scenes (benchmark issue 7, peers).

Usage:
    python benchmarks/bench_peers.py [--n 500 4000] [--steps S] [--repeats 3] [--threads 1 2]
                                     [--scenes dry-linear dry-hertz wet-willett wet-soulie]
                                     [--no-check] [--json out.json]

Scenes (fixed, seeded; benchmarks/peers/common.py): spheres with diameters uniform by mass in
[1, 3] mm (dmax/dmin = 3), dense periodic packings at 10 kPa made by wetdem.packing.periodic
(compaction friction 0, then 30 degrees; 500 spheres, tiled k x k x k for n = 500 k^3, cached
in build/peers-cache), exported (positions, radii, cell) to the peers; every
code starts from that state (zero velocities, no history) with the same time step and runs the
same warm-up and timed step counts under an axial strain rate along z (inertial number 1e-3,
lateral strain 0).

* dry-linear: wetdem linear law (Y = 50 MPa, P = 0.5, 30 degrees, local damping 0.2) vs YADE
  FrictMat + Law2_ScGeom_FrictPhys_CundallStrack (NewtonIntegrator damping 0.2), with
  Ig2_Sphere_Sphere_ScGeom's avoidGranularRatcheting off (wetdem does not scale the relative
  velocity by (R1 + R2) / (R1 + R2 - overlap)).
* dry-hertz: wetdem Hertz-Mindlin (E = 50 MPa, nu = 0.25, 30 degrees, restitution 0.5 by a
  dashpot, no local damping) vs LIGGGHTS ``gran model hertz tangential history`` (the same E, nu,
  mu, and the restitution that gives wetdem's dashpot ratio beta through LIGGGHTS' formula;
  ``tangential_damping off``: wetdem's dashpot is normal only).
  The strain: ``fix deform ... remap v`` with the atoms started on the affine velocity field, so
  that LIGGGHTS' contacts see the mean strain rate as wetdem's (and YADE's) do; ``remap x``
  (``--liggghts-remap x``) leaves it out of every contact velocity, and zz came out 10 % low.
* wet-willett: dry-linear + Willett bridges (wetdem ``willett`` vs YADE ViscElCapMat
  ``Willett_numeric``), the same volume V = 1e-3 R_mean^3 in every bridge, one per contact.
  Its stresses differ under strain (mean +5 %): YADE's ViscEl law takes the periodic image's
  shift velocity with the wrong sign (tests/test_peers.py, PEERS.md, stop 23).
* wet-soulie: dry-hertz + Soulie bridges (wetdem ``soulie`` vs LIGGGHTS ``cohesion
  easo/capillary/viscous``, fluid viscosity 0), wetdem's V equal to LIGGGHTS' mean bridge volume.

Results and their discussion: benchmarks/PEERS.md (``--markdown FILE.json...`` prints its table).
Timings: wetdem in this process (``Scene.run`` only), YADE's ``O.run`` timed inside YADE,
LIGGGHTS' own "Loop time"; start-up, packing and I/O excluded. YADE runs on 1 or 2 OpenMP
threads (``-j``), LIGGGHTS on 1 or 2 MPI ranks (it has no threads). Runs are interleaved
(repeat x threads x scene x code) and the medians are reported with their ratios.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
# The shared machine is oversubscribed: spinning OpenMP threads (wetdem, YADE -j2) and
# busy-polling MPI ranks (LIGGGHTS -np 2) then lose whole time slices. Threads that sleep
# when idle are kept for every code (set before libgomp is loaded; YADE inherits it).
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
sys.path.insert(0, str(HERE / "peers"))

import checks  # noqa: E402
import common as C  # noqa: E402
import liggghts_run as L  # noqa: E402

import wetdem as wd  # noqa: E402

SCENES = {
    "dry-linear": {"packing": "linear", "peer": "yade", "water": None},
    "dry-hertz": {"packing": "hertz_mindlin", "peer": "liggghts", "water": None},
    "wet-willett": {"packing": "linear", "peer": "yade", "water": "willett"},
    "wet-soulie": {"packing": "hertz_mindlin", "peer": "liggghts", "water": "soulie"},
}
YADE = shutil.which("yade")
RATE_SCALE = 1.0
LIGGGHTS_REMAP = "v"


# ----------------------------------------------------------------------------- scene set-up
def wet_setup(p: C.Packing, law: str) -> dict:
    """Bridge volume, interaction range and the peers' liquid parameters of a wet scene."""
    vol = C.bridge_volume(p)
    r = p.radii
    rmax = float(r.max())
    # largest rupture distance of any pair (largest spheres) with a margin
    rup = float(
        wd.capillary.evaluate(law, rmax, rmax, 0.0, volume=vol, contact_angle=C.CONTACT_ANGLE)[
            "rupture_distance"
        ]
    )
    out = {"law": law, "volume": vol, "interaction_range": 1.1 * rup, "rupture_max": rup}
    if law == "soulie":
        i, j = contacts(p)
        c = L.liquid_content_for(r, i, j, vol)
        vl = L.bridge_volume(r[i], r[j], c)
        rup_l = (1.0 + 0.5 * C.CONTACT_ANGLE) * float(vl.max()) ** (1 / 3)
        out.update(
            liquid_content=c,
            liggghts_volume_min=float(vl.min()),
            liggghts_volume_max=float(vl.max()),
            # neighbour cut-off factor on the radius sum, past the largest rupture distance
            max_ratio=1.0 + 1.2 * rup_l / (2 * float(r.min())),
        )
    return out


def contacts(p: C.Packing):
    """Index pairs (i, j) in contact in the exported state (periodic minimum image)."""
    from scipy.spatial import cKDTree

    edge = np.diag(p.cell)
    t = cKDTree(p.positions, boxsize=edge)
    pairs = t.query_pairs(2 * float(p.radii.max()), output_type="ndarray")
    d = p.positions[pairs[:, 1]] - p.positions[pairs[:, 0]]
    d -= edge * np.round(d / edge)
    touch = np.linalg.norm(d, axis=1) < p.radii[pairs[:, 0]] + p.radii[pairs[:, 1]]
    return pairs[touch, 0], pairs[touch, 1]


def wetdem_scene(name: str, p: C.Packing, wet: dict | None):
    law = SCENES[name]["packing"]
    if law == "linear":
        mat, damping = C.linear_material(), C.LOCAL_DAMPING
    else:
        mat, damping = C.hertz_material(), 0.0
    kw = {"interaction_range": wet["interaction_range"]} if wet else {}
    s = wd.Scene(
        p.positions,
        p.radii,
        mat,
        wd.PeriodicCell(p.cell),
        timestep=p.timestep,
        local_damping=damping,
        **kw,
    )
    if wet:
        n_contacts = int(np.count_nonzero(s.interactions()["gap"] < 0))
        total = wet["volume"] * n_contacts
        w = total * 1000.0 / float(np.sum(s.masses))
        s.wet(wd.Water(wet["law"], water_content=w, contact_angle=C.CONTACT_ANGLE))
    s.set_strain_rate([0.0, 0.0, C.strain_rate() * RATE_SCALE])
    return s


def run_wetdem(name, p, wet, threads, warmup, steps) -> dict:
    with wd.num_threads(threads):
        s = wetdem_scene(name, p, wet)
        s.run(0)
        stress0 = s.stress()
        s.run(warmup, chunk=max(warmup, 1), keep_last_good=False)
        t = time.perf_counter()
        s.run(steps, chunk=steps, keep_last_good=False)
        sec = time.perf_counter() - t
    inter = s.interactions()
    out = {
        "seconds": sec,
        "stress0": stress0.tolist(),
        "stress": s.stress().tolist(),
        "stress_contact": s.stress("contact").tolist(),
        "stress_capillary": s.stress("capillary").tolist(),
        "contacts": int(np.count_nonzero(inter["in_contact"])),
        "pairs": len(inter["i"]),
    }
    if wet:
        h = s.hydraulic_state()
        out["bridges"] = h["n_bridges"]
    return out


# ----------------------------------------------------------------------------- peers
def run_yade(name, p_path, p, wet, threads, warmup, steps, tmp) -> dict:
    cfg = {
        "packing": str(p_path),
        "scene": "wet" if wet else "dry",
        "young": C.YOUNG,
        "stiffness_ratio": C.STIFFNESS_RATIO,
        "friction_deg": C.FRICTION_DEG,
        "density": C.DENSITY,
        "local_damping": C.LOCAL_DAMPING,
        "timestep": p.timestep,
        "strain_rate": C.strain_rate() * RATE_SCALE,
        "warmup": warmup,
        "steps": steps,
        "stress_at_zero": True,
        "output": str(Path(tmp) / "yade_out.json"),
    }
    if wet:
        cfg.update(
            bridge_volume=wet["volume"],
            surface_tension=C.SURFACE_TENSION,
            contact_angle=C.CONTACT_ANGLE,
        )
    cfg_path = Path(tmp) / "yade_cfg.json"
    cfg_path.write_text(json.dumps(cfg))
    res = subprocess.run(
        [YADE, "-j", str(threads), "-n", "-x", str(HERE / "peers" / "yade_run.py"), str(cfg_path)],
        capture_output=True,
        text=True,
        cwd=tmp,
        timeout=7200,
    )
    if res.returncode != 0 or not Path(cfg["output"]).exists():
        raise RuntimeError(
            f"YADE failed ({res.returncode}):\n{res.stdout[-2000:]}{res.stderr[-3000:]}"
        )
    out = json.loads(Path(cfg["output"]).read_text())
    out["stress0"] = out.pop("stress_step1")
    return out


def run_liggghts(name, p, wet, procs, warmup, steps, tmp) -> dict:
    data = Path(tmp) / "data.liggghts"
    if not data.exists():
        L.write_data(data, p.positions, p.radii, p.cell, C.DENSITY)
    beta = C.hertz_material().damping_ratio
    cfg = {
        "data": str(data),
        "young": C.YOUNG,
        "poisson": C.POISSON,
        "friction_deg": C.FRICTION_DEG,
        "restitution": L.textbook_restitution(beta),
        "timestep": p.timestep,
        "strain_rate": C.strain_rate() * RATE_SCALE,
        "skin": 0.25 * float(np.median(p.radii)),  # wetdem's default Verlet skin
        # remap v: the atoms carry the affine velocity field (as wetdem's contacts see L d);
        # remap x: LIGGGHTS' usual set-up, whose contacts never see it (PEERS.md, stop 23)
        "affine_velocity": LIGGGHTS_REMAP == "v",
        "box_z": float(p.cell[2, 2]),
        "warmup": warmup,
        "steps": steps,
        "thermo_every": warmup + steps,
    }
    if wet:
        cfg["wet"] = {
            "surface_tension": C.SURFACE_TENSION,
            "contact_angle": C.CONTACT_ANGLE,
            "max_ratio": wet["max_ratio"],
            "liquid_content": wet["liquid_content"],
        }
    out = L.run(cfg, Path(tmp) / f"lig-{procs}", procs=procs)
    st = out.pop("stress")
    out["stress0"] = st[0]
    out["stress"] = st[warmup + steps]
    return out


# ----------------------------------------------------------------------------- report
def mean_stress(s) -> float:
    return float(np.trace(np.asarray(s))) / 3.0


def machine() -> str:
    cpu = "?"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{platform.machine()}, {os.cpu_count()} cores, {cpu}, {platform.platform()}"


def git_commit() -> str:
    try:
        return subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            cwd=HERE,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "?"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--n",
        type=int,
        nargs="+",
        default=[500, 4000],
        help="sphere counts; 500 k^3 tiles the 500-sphere packing, others are compacted",
    )
    ap.add_argument(
        "--steps", type=int, default=None, help="timed steps (default 1e6 / n, at least 100)"
    )
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--scenes", nargs="+", default=list(SCENES), choices=list(SCENES))
    ap.add_argument(
        "--rate-scale",
        type=float,
        default=1.0,
        help="multiply the axial strain rate (0: same steps at fixed cell, for the stress check)",
    )
    ap.add_argument(
        "--liggghts-remap",
        choices=["v", "x"],
        default="v",
        help="LIGGGHTS' fix deform: v (default) starts the atoms on the affine velocity field "
        "and offsets the ghosts' velocities, so that its contacts see the mean strain rate as "
        "wetdem's do; x moves positions only (its contacts never see the mean strain rate)",
    )
    ap.add_argument("--no-check", action="store_true", help="skip the two-sphere checks")
    ap.add_argument("--json", help="write every figure to this file")
    a = ap.parse_args(argv)
    global RATE_SCALE, LIGGGHTS_REMAP
    RATE_SCALE = a.rate_scale
    LIGGGHTS_REMAP = a.liggghts_remap

    have = {"yade": YADE is not None, "liggghts": L.available()}
    print(f"date {datetime.datetime.now().isoformat(timespec='seconds')}, commit {git_commit()}")
    print(f"machine: {machine()}")
    print(f"load average at start: {os.getloadavg()}")
    print(
        f"wetdem {wd.__version__}; YADE {YADE or 'absent'}; LIGGGHTS "
        f"{L.version() if have['liggghts'] else 'absent'}"
    )
    report = {"args": vars(a), "machine": machine(), "commit": git_commit(), "sizes": {}}
    if not a.no_check:
        report["checks"] = run_checks(have)
    for n in a.n:
        report["sizes"][n] = bench_size(n, a, have)
    if a.json:
        Path(a.json).write_text(json.dumps(report, indent=1))
    print(f"load average at end: {os.getloadavg()}")
    return report


def run_checks(have) -> dict:
    out = {}
    r1, r2 = 0.5e-3, 1.5e-3  # the smallest and largest spheres of the scenes
    rm = 0.5 * (r1 + r2)
    if have["yade"]:
        c = checks.willett_vs_yade(
            r1, r2, C.BRIDGE_VOLUME_STAR * rm**3, young=C.YOUNG, stiffness_ratio=C.STIFFNESS_RATIO
        )
        out["willett_yade"] = c
        print(
            f"check Willett, YADE vs wetdem, R = {r1 * 1e3:g}/{r2 * 1e3:g} mm, V* = "
            f"{C.BRIDGE_VOLUME_STAR:g}: max relative force difference {c['max_rel_diff']:.2e} "
            f"over gaps {c['gaps'][0]:.3g}-{c['gaps'][-1]:.3g} m; kn {c['kn_yade']:.6g} vs "
            f"{c['kn_wetdem']:.6g} N/m, ks/kn {c['ks_over_kn_yade']:g}; capillary force in "
            f"contact: YADE {c['capillary_in_contact_yade']:.3g} N, wetdem "
            f"{c['capillary_in_contact_wetdem']:.3g} N"
        )
    if have["liggghts"]:
        c = checks.soulie_vs_liggghts(r1, r2, 0.01, young=C.YOUNG, poisson=C.POISSON)
        out["soulie_liggghts"] = c
        print(
            f"check Soulie, LIGGGHTS easo/capillary/viscous vs wetdem, R = {r1 * 1e3:g}/"
            f"{r2 * 1e3:g} mm, liquid content 0.01 (V = {c['volume']:.4g} m^3): max relative "
            f"force difference {c['max_rel_diff']:.2e} over {len(c['gaps'])} gaps; in contact "
            f"{c['capillary_in_contact_liggghts']:.6g} vs {c['capillary_in_contact_wetdem']:.6g} "
            f"N; rupture {c['rupture_distance']:.6g} vs {c['wetdem_rupture_distance']:.6g} m"
        )
    return out


def bench_size(n, a, have) -> dict:
    steps = a.steps or max(100, round(1e6 / n))  # default: 1e6 particle-steps per run
    a = argparse.Namespace(**{**vars(a), "steps": steps})
    t0 = time.time()
    packs = {law: C.packing(n, law) for law in {SCENES[s]["packing"] for s in a.scenes}}
    print(f"packings ready ({time.time() - t0:.0f} s)")
    wets = {}
    for s in a.scenes:
        law = SCENES[s]["water"]
        if law:
            wets[s] = wet_setup(packs[SCENES[s]["packing"]], law)
    times = {(s, code, th): [] for s in a.scenes for code in ("wetdem", "peer") for th in a.threads}
    last = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmps = {s: Path(tmp) / s for s in a.scenes}
        for d in tmps.values():
            d.mkdir()
        paths = {law: Path(tmp) / f"packing-{law}.npz" for law in packs}
        for law, p in packs.items():  # the export every code reads
            p.save(paths[law])
        for rep in range(a.repeats):
            for th in a.threads:
                for s in a.scenes:
                    p, wet = packs[SCENES[s]["packing"]], wets.get(s)
                    r = run_wetdem(s, p, wet, th, a.warmup, a.steps)
                    times[(s, "wetdem", th)].append(r["seconds"])
                    last[(s, "wetdem", th)] = r
                    peer = SCENES[s]["peer"]
                    if not have[peer]:
                        continue
                    if peer == "yade":
                        path = paths[SCENES[s]["packing"]]
                        q = run_yade(s, path, p, wet, th, a.warmup, a.steps, tmps[s])
                    else:
                        q = run_liggghts(s, p, wet, th, a.warmup, a.steps, tmps[s])
                    times[(s, "peer", th)].append(q["seconds"])
                    last[(s, "peer", th)] = q
                    print(
                        f"  n={n} rep {rep} {s} {th} thr: wetdem {r['seconds']:.3f} s, "
                        f"{peer} {q['seconds']:.3f} s"
                        + ("" if q.get("whitelisted", True) else " (LIGGGHTS unoptimised model)"),
                        flush=True,
                    )
    return summarise(n, a, packs, wets, times, last)


def summarise(n, a, packs, wets, times, last) -> dict:
    out = {"packings": {k: v.report for k, v in packs.items()}, "wet": wets, "scenes": {}}
    print(f"\n== n = {n}, {a.steps} timed steps (after {a.warmup}), medians of {a.repeats} ==")
    for law, p in packs.items():
        rep = p.report
        print(
            f"packing {law}: porosity {rep['porosity']:.3f}, Z {rep['coordination']:.2f}, "
            f"dt {p.timestep:.4g} s, cell {np.diag(p.cell)[0] * 1e3:.2f} mm"
        )
    print(
        "particle-steps/s (M), same thread / MPI-rank count on both sides (per core = /thr)\n"
        f"{'scene':12s} {'thr':>3s} {'wetdem':>12s} {'peer':>9s} {'peer':>11s} "
        f"{'wetdem/peer':>11s}"
    )
    for s in a.scenes:
        peer = SCENES[s]["peer"]
        rows = {}
        for th in a.threads:
            tw = times[(s, "wetdem", th)]
            tp = times[(s, "peer", th)]
            mw = statistics.median(tw)
            pw = n * a.steps / mw
            row = {"threads": th, "wetdem_seconds": tw, "wetdem_rate": pw}
            line = f"{s:12s} {th:3d} {pw / 1e6:12.3f}"
            if tp:
                mp = statistics.median(tp)
                pp = n * a.steps / mp
                row.update(peer=peer, peer_seconds=tp, peer_rate=pp, ratio=pw / pp)
                line += f" {peer:>9s} {pp / 1e6:11.3f} {pw / pp:11.2f}"
            rows[th] = row
            print(line)
        if len(a.threads) > 1 and rows[a.threads[0]].get("peer_rate"):
            t1, t2 = a.threads[0], a.threads[-1]
            sw = rows[t2]["wetdem_rate"] / rows[t1]["wetdem_rate"]
            sp = rows[t2]["peer_rate"] / rows[t1]["peer_rate"]
            print(f"{'':12s} speed-up {t1} -> {t2}: wetdem {sw:.2f}, {peer} {sp:.2f}")
        # physics: stress of the exported state and after the same steps
        th = a.threads[0]
        w, q = last[(s, "wetdem", th)], last.get((s, "peer", th))
        phys = {"wetdem": w, "peer": q}
        if q:
            m0w, m0p = mean_stress(w["stress0"]), mean_stress(q["stress0"])
            m1w, m1p = mean_stress(w["stress"]), mean_stress(q["stress"])
            zz = (w["stress"][2][2], q["stress"][2][2])
            phys.update(
                mean0=(m0w, m0p),
                mean_end=(m1w, m1p),
                zz_end=zz,
                rel0=(m0w - m0p) / m0p,
                rel_end=(m1w - m1p) / m1p,
            )
            extra = ""
            if SCENES[s]["water"]:
                extra = (
                    f"; wetdem capillary part {mean_stress(w['stress_capillary']):.1f} Pa, "
                    f"{w['bridges']} bridges"
                )
            print(
                f"{'':12s} mean stress start {m0w:.1f} vs {m0p:.1f} Pa ({(m0w - m0p) / m0p:+.2%}), "
                f"after {a.warmup + a.steps} steps {m1w:.1f} vs {m1p:.1f} Pa "
                f"({(m1w - m1p) / m1p:+.2%}); szz {zz[0]:.1f} vs {zz[1]:.1f} Pa{extra}"
            )
        out["scenes"][s] = {"rows": rows, "physics": phys}
    return out


def markdown(reports) -> str:
    """PEERS.md throughput table from the --json files of one or more invocations."""
    out = [
        "| n | scene | threads | wetdem [M/s] | peer | peer [M/s] | wetdem/peer | paired "
        "| runs wetdem/peer [s] | target |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for rep in reports:
        for n, size in rep["sizes"].items():
            for s, sc in size["scenes"].items():
                for th, row in sc["rows"].items():
                    if "peer_rate" not in row:
                        continue
                    target = 8 if row["peer"] == "yade" else 2
                    tw, tp = row["wetdem_seconds"], row["peer_seconds"]
                    # median of the ratios of the runs made back to back
                    paired = statistics.median(b / a for a, b in zip(tw, tp))
                    runs = " ".join(f"{a:.2f}/{b:.2f}" for a, b in zip(tw, tp))
                    out.append(
                        f"| {n} | {s} | {th} | {row['wetdem_rate'] / 1e6:.3f} | {row['peer']} | "
                        f"{row['peer_rate'] / 1e6:.3f} | {row['ratio']:.2f} | {paired:.2f} "
                        f"| {runs} | {target} |"
                    )
    return "\n".join(out)


if __name__ == "__main__":
    if sys.argv[1:2] == ["--markdown"]:
        print(markdown([json.loads(Path(f).read_text()) for f in sys.argv[2:]]))
    else:
        main()
