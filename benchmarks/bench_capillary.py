"""Cost and accuracy of every capillary law (wetdem.capillary).

Cost: nanoseconds per bridge through the vectorised C++ path (large arrays, medians of repeated
interleaved runs, 1 thread and all threads). Accuracy: force and volume errors against the exact
Young-Laplace solution over radius ratio 1-5, gap 0..rupture, u* = s (R1+R2)/(2 gamma) in
1-1000 and contact angle 0-40 deg; volume laws are evaluated at the exact bridge's volume.
Where the exact bridge exists but a law has ruptured already, the error counts as 1 (100 %);
the column 'lost' gives that fraction.

Writes benchmarks/out/capillary_bench.csv and capillary_bench.png; prints the table.
Usage: python benchmarks/bench_capillary.py [--quick]
"""

from __future__ import annotations

import argparse
import csv
import statistics
import time
import warnings
from pathlib import Path

import numpy as np

import wetdem
import wetdem.capillary as cap

OUT = Path(__file__).resolve().parent / "out"
GAMMA = 0.0728
THETAS = np.radians([0.0, 10.0, 20.0, 30.0, 40.0])

SUCTION_LAWS = [
    ("young_laplace", {}),
    ("young_laplace_table[coarse]", {"resolution": "coarse"}),
    ("young_laplace_table[default]", {"resolution": "default"}),
    ("young_laplace_table[fine]", {"resolution": "fine"}),
    ("toroidal", {}),
]
VOLUME_LAWS = [
    ("willett", {}),
    ("willett_simple", {}),
    ("rabinovich", {}),
    ("soulie", {}),
    ("richefeu", {}),
]


def sample(n, rng):
    ratio = np.exp(rng.uniform(0, np.log(5), n))
    r1 = np.full(n, 1e-4)
    r2 = r1 * ratio
    u = np.exp(rng.uniform(0, np.log(1000), n))
    s = u * GAMMA / (0.5 * (r1 + r2))
    theta = rng.choice(THETAS, n)
    rup = cap.evaluate(
        "young_laplace", r1, r2, 0.0, suction=s, surface_tension=GAMMA, contact_angle=theta
    )["rupture_distance"]
    gap = rng.uniform(0, 1, n) * rup
    return r1, r2, gap, s, theta


def law_name(name):
    return name.split("[")[0]


def call(name, kw, r1, r2, gap, s=None, v=None, theta=0.0):
    law = law_name(name)
    if law == "constant":
        return cap.evaluate(law, r1, r2, gap, force=1e-5, max_distance=1e-5)
    ctl = {"suction": s} if cap.laws()[law]["control"] == "suction" else {"volume": v}
    return cap.evaluate(law, r1, r2, gap, surface_tension=GAMMA, contact_angle=theta, **ctl, **kw)


def accuracy(n, rng):
    r1, r2, gap, s, theta = sample(n, rng)
    ex = cap.evaluate(
        "young_laplace", r1, r2, gap, suction=s, surface_tension=GAMMA, contact_angle=theta
    )
    res = {}
    for name, kw in SUCTION_LAWS[1:]:
        o = call(name, kw, r1, r2, gap, s=s, theta=theta)
        ef = np.where(o["exists"], np.abs(o["force"] / ex["force"] - 1), 1.0)
        ev = np.where(o["exists"], np.abs(o["volume"] / ex["volume"] - 1), 1.0)
        res[name] = (ef, ev, float(np.mean(ex["exists"] & ~o["exists"])))
    for name, kw in VOLUME_LAWS:
        o = call(name, kw, r1, r2, gap, v=ex["volume"], theta=theta)
        ef = np.where(o["exists"], np.abs(o["force"] / ex["force"] - 1), 1.0)
        res[name] = (ef, np.full(n, np.nan), float(np.mean(ex["exists"] & ~o["exists"])))
    return res


def timing(n_fast, n_exact, reps, rng):
    r1, r2, gap, s, _ = sample(2000, rng)
    theta = np.radians(20.0)
    ex = cap.evaluate(
        "young_laplace", r1, r2, gap, suction=s, surface_tension=GAMMA, contact_angle=theta
    )
    live = np.flatnonzero(ex["exists"])  # gaps were drawn for other angles: keep live bridges
    idx = live[rng.integers(0, live.size, n_fast)]
    big = [x[idx] for x in (r1, r2, gap, s, ex["volume"])]
    small = [x[live[:n_exact]] for x in (r1, r2, gap, s, ex["volume"])]
    for name, kw in SUCTION_LAWS[1:4]:  # build the tables outside the timed loop
        call(name, kw, *big[:3], s=big[3], theta=theta)
    laws = SUCTION_LAWS + VOLUME_LAWS + [("constant", {})]
    threads = {1: {}, wetdem._core.get_num_threads(): {}}
    for nt in threads:
        wetdem._core.set_num_threads(nt)
        times = {name: [] for name, _ in laws}
        for _ in range(reps):  # interleaved: every law once per repetition
            for name, kw in laws:
                a = small if name == "young_laplace" else big
                t0 = time.perf_counter()
                call(name, kw, a[0], a[1], a[2], s=a[3], v=a[4], theta=theta)
                times[name].append((time.perf_counter() - t0) / len(a[0]) * 1e9)
        threads[nt] = {k: statistics.median(v) for k, v in times.items()}
    wetdem._core.set_num_threads(max(threads))
    # C++ evaluator alone (single thread, force only): what an inlined DEM loop pays.
    kern = {}
    for name, kw in laws:
        a = small if name == "young_laplace" else big
        law = law_name(name)
        ctl = a[3] if cap.laws()[law]["control"] == "suction" else a[4]
        tab = cap.get_table(theta, kw["resolution"]) if "resolution" in kw else None
        kern[name] = wetdem._core.capillary.kernel_cost(
            law, a[0], a[1], a[2], ctl, GAMMA, theta, reps, tab
        )[0]
    threads["kernel"] = kern
    return threads


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="smaller sample (smoke test)")
    args = ap.parse_args()
    warnings.simplefilter("ignore")  # validity warnings are expected for some closed forms
    rng = np.random.default_rng(2026)
    n_acc = 300 if args.quick else 2000
    t0 = time.perf_counter()
    acc = accuracy(n_acc, rng)
    t_acc = time.perf_counter() - t0
    tim = timing(
        20_000 if args.quick else 400_000, 50 if args.quick else 400, 3 if args.quick else 7, rng
    )
    kern = tim.pop("kernel")
    nts = sorted(tim)
    OUT.mkdir(exist_ok=True)
    rows = []
    for name, _ in SUCTION_LAWS + VOLUME_LAWS + [("constant", {})]:
        ef, ev, lost = acc.get(name, (np.array([0.0]), np.array([0.0]), 0.0))
        if name == "constant":
            ef = ev = np.array([np.nan])
        rows.append(
            {
                "law": name,
                **{f"ns_per_eval_{nt}thr": round(tim[nt][name], 1) for nt in nts},
                "ns_cpp_eval_1thr": round(kern[name], 1),
                "force_err_median": float(np.nanmedian(ef)),
                "force_err_p95": float(np.nanpercentile(ef, 95)),
                "force_err_max": float(np.nanmax(ef)),
                "volume_err_max": float(np.nanmax(ev)) if np.any(np.isfinite(ev)) else float("nan"),
                "no_bridge_fraction": lost,
            }
        )
    with open(OUT / "capillary_bench.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    hdr = (
        f"{'law':30s}"
        + "".join(f"{'ns/eval ' + str(nt) + 'thr':>16s}" for nt in nts)
        + f"{'C++ eval ns':>13s}{'F err med':>11s}{'F err p95':>11s}"
        + f"{'F err max':>11s}{'V err max':>11s}{'lost':>7s}"
    )
    print(f"accuracy sample: {n_acc} bridges (exact reference took {t_acc:.1f} s)")
    print(hdr)
    for r in rows:
        print(
            f"{r['law']:30s}"
            + "".join(f"{r[f'ns_per_eval_{nt}thr']:16.1f}" for nt in nts)
            + f"{r['ns_cpp_eval_1thr']:13.1f}{r['force_err_median']:11.2e}"
            + f"{r['force_err_p95']:11.2e}"
            f"{r['force_err_max']:11.2e}{r['volume_err_max']:11.2e}"
            f"{r['no_bridge_fraction']:7.3f}"
        )
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 5))
        floor = 1e-7  # the exact law is the reference: drawn at this floor
        for r in rows:
            if r["law"] == "constant":
                continue
            x = r["ns_cpp_eval_1thr"]
            y = max(r["force_err_max"], floor)
            pts = ax.scatter(x, y)
            ax.scatter(
                x,
                max(r["force_err_median"], floor),
                facecolors="none",
                edgecolors=pts.get_facecolor(),
            )
            label = r["law"] + (" (reference)" if r["law"] == "young_laplace" else "")
            ax.annotate(label, (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("cost [ns per C++ eval(), 1 thread]")
        ax.set_ylabel("relative force error vs exact Young-Laplace\n(filled: max, open: median)")
        ax.set_title(
            "wetdem capillary laws: accuracy vs cost\n"
            "ratio 1-5, u* 1-1000, theta 0-40 deg, gap 0..rupture"
        )
        ax.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        fig.savefig(OUT / "capillary_bench.png", dpi=120)
    except ImportError:
        pass
    print(f"wrote {OUT / 'capillary_bench.csv'} and {OUT / 'capillary_bench.png'}")


if __name__ == "__main__":
    main()
