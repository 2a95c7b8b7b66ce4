#!/usr/bin/env python3
"""The paper's adaptation claim across the faults a robot really has (docs/defects.md): every defect of
hk_sim.defects, paradigms h, p and m with the paper's H1 (config/paper.yaml) and p with the steerable DEP
(config/dep.yaml), the paper's schedule, the defect from the defective test's time; goals in both tests.

    .venv/bin/python scripts/defects.py                       # every defect x 4 x seeds 1-10 (runs/defects)
    .venv/bin/python scripts/defects.py --quick               # the quick schedule, seeds 1 2: the smoke variant
    .venv/bin/python scripts/defects.py --publish             # ... and the results into docs/

The runs are a sweep (hk_bringup.sweep: dask, resumable; a rerun runs only what is not finished). Until the defect
starts a run does not depend on it, so each seed's normal test is the same for every defect: the report checks it.
Writes into --out: results.csv (a row per run), behaviour.csv (what H2's actions did in both tests of p's runs),
goals.png (defective goals per defect and paradigm) and report.md (the table, the tests, what p's runs show where
p lost more than a fifth); --publish copies them into docs/ as defects_* and puts the table into docs/defects.md.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from hk_bringup.behaviour import ACTIONS, action_effects
from hk_bringup.experiments import (
    add_run_arguments,
    mean_sd,
    run_all,
    run_changes,
    seeds_of,
    test_length,
    write_table,
)
from hk_bringup.results import columns, read_trace
from hk_bringup.sweep import Sweep, Task, tasks_of
from hk_common.files import write_atomic
from hk_common.schedule import Schedule
from hk_sim.defects import DEFECTS
from hk_sim.trace import plt  # (matplotlib without a display)

ROOT = Path(__file__).resolve().parents[1]
# label: (parameters file, paradigms): the paper's H1 in h, p, m; the steerable DEP in the framework
FORMS = {"hk": (ROOT / "config" / "paper.yaml", ("h", "p", "m")), "dep": (ROOT / "config" / "dep.yaml", ("p",))}
LABELS = {("hk", "h"): "h", ("hk", "p"): "p", ("hk", "m"): "m", ("dep", "p"): "DEP p"}
KEEPS = 0.8                 # the share of its normal goals p should keep (the target)
COLUMNS = ("form", "paradigm", "defect", "seed", "goals_normal", "goals_defect", "path_m_normal", "path_m_defect",
           "collisions_normal", "collisions_defect", "wall_s")
# Changes of the framework itself (not of what H2 knows of the defect) tried where p lost more than a fifth: name ->
# (what it is, the sections' changes).
VARIANTS = {"strong_b": ("the slower side's b 0.25 in a turn, not the paper's 0.5 (twice the turning authority)",
                         {"h2": {"b_actions": (0.25, 1.0, 0.25, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.25, 1.0, 0.25)}})}
TABLE_START, TABLE_END = "<!-- defects table: scripts/defects.py --publish -->", "<!-- end of the defects table -->"


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "defects", help="where the runs and results go")
    ap.add_argument("--defects", nargs="+", choices=list(DEFECTS), default=list(DEFECTS), help="the defects "
                    "(default: all)")
    ap.add_argument("--forms", nargs="+", choices=list(FORMS), default=list(FORMS), help="hk: the paper's H1 in "
                    "h, p, m; dep: the steerable DEP in p (default both)")
    ap.add_argument("--variants", nargs="*", choices=list(VARIANTS), default=[], help="framework variants to run "
                    "in p where p lost more than a fifth of its goals: " + "; ".join(f"{k}: {v[0]}" for k, v in
                                                                                   VARIANTS.items()))
    ap.add_argument("--publish", action="store_true", help="also write the results into docs/ (defects_*.csv, "
                    "defects_goals.png, defects_report.md, the table of docs/defects.md)")
    add_run_arguments(ap)
    args = ap.parse_args(argv)
    args.seeds = seeds_of(args)
    return args


def sweep(args, form: str, variant: str | None = None, defects=None) -> Sweep:
    """The runs of a form (its paradigms under ``defects``, default all of --defects), or of p in a variant."""
    config, paradigms = FORMS[form]
    changes = run_changes(args)
    if variant is not None:
        changes = {**changes, **VARIANTS[variant][1]}
        paradigms = ("p",)
    out = args.out / (form if variant is None else f"{form}_{variant}")
    return Sweep(out, tasks_of([("sim.defect", defects or args.defects)], paradigms, args.seeds), {"*": config},
                 changes)


def lost(rows: list[dict], defects) -> list[tuple[str, str]]:
    """(defect, form) where p (or DEP in p) kept less than KEEPS of its normal goals."""
    by = groups(rows)
    return [(d, form) for d in defects for form, lab in (("hk", "p"), ("dep", "DEP p"))
            if (d, lab) in by and kept(by[d, lab]) < KEEPS]


def label(row: dict) -> str:
    return LABELS[row["form"], row["paradigm"]]


def cell(rows: list[dict], key: str) -> np.ndarray:
    return np.array([r[key] for r in rows], dtype=float)


def kept(rows: list[dict]) -> float:
    """The defective test's goals as a share of the normal test's (means over the seeds); NaN without goals."""
    normal = cell(rows, "goals_normal").mean()
    return cell(rows, "goals_defect").mean() / normal if normal > 0 else float("nan")


def mann_whitney_p(rows: list[dict]) -> float:
    from scipy.stats import mannwhitneyu
    a, b = cell(rows, "goals_defect"), cell(rows, "goals_normal")
    if len(a) < 2 or np.ptp(np.concatenate([a, b])) == 0:
        return float("nan")
    return float(mannwhitneyu(a, b, alternative="two-sided")[1])


def groups(rows: list[dict]) -> dict[tuple[str, str], list[dict]]:
    """(defect, paradigm label) -> its runs in seed order."""
    out: dict = {}
    for r in sorted(rows, key=lambda r: r["seed"]):
        out.setdefault((r["defect"], label(r)), []).append(r)
    return out


def table(rows: list[dict], defects, labels) -> list[str]:
    """The Markdown table: per defect and paradigm the defective goals, their share of the normal goals, and the
    Mann-Whitney p of the defective against the normal test."""
    by = groups(rows)
    lines = ["| defect | " + " | ".join(f"{lab}: defective goals (normal) | kept | p" for lab in labels) + " |",
             "|---|" + "---|---|---|" * len(labels)]
    for d in defects:
        cells = []
        for lab in labels:
            runs = by.get((d, lab))
            if not runs:
                cells += ["-", "-", "-"]
                continue
            g = cell(runs, "goals_defect")
            cells += [f"{mean_sd(g)} [{g.min():.0f}, {g.max():.0f}] ({cell(runs, 'goals_normal').mean():.1f})",
                      f"{kept(runs):.2f}", f"{mann_whitney_p(runs):.2g}"]
        lines.append(f"| {d} | " + " | ".join(cells) + " |")
    return lines


def effects(args, form: str, task: Task) -> dict:
    """What H2's actions did in both tests of one of p's runs (hk_bringup.behaviour), and the robot's speed."""
    runs = sweep(args, form)
    cfg = runs.config(task)
    trace = read_trace(runs.run_dir(task) / "trajectory.csv")
    windows = Schedule(cfg.task, cfg.sim.control_dt).windows
    row = {"form": form, "defect": dict(task.values)["sim.defect"], "seed": task.seed}
    for case in ("normal", "defect"):
        a, b = windows[case]
        part = trace[a:b]
        speed = np.hypot(*columns(part, "vx", "vy").T)
        row[f"speed_{case}"] = float(speed.mean())
        row.update({f"{k}_{case}": v for k, v in action_effects(part, cfg).items()})
    return row


def behaviour_lines(rows: list[dict], actions: list[dict], defects) -> list[str]:
    """Where p lost more than a fifth of its goals: what its actions did, the defective test against the normal."""
    by = groups(rows)
    lost = [(d, lab) for d in defects for lab in ("p", "DEP p") if (d, lab) in by and kept(by[d, lab]) < KEEPS]
    if not lost:
        return [f"p kept at least {KEEPS:g} of its normal goals under every defect.", ""]
    lines = [f"Where p kept less than {KEEPS:g} of its normal goals, what its actions did (behaviour.csv; means over "
             "the seeds, normal test -> defective test): the share of the steps in each action, the wheels' "
             "left/right ratio and the yaw rate (rad/s, positive to the left of the motion) in it, the speed "
             "(m/s):", "",
             "| defect | paradigm | kept | " + " | ".join(f"{a}: share, wheel ratio, yaw" for a in ACTIONS) +
             " | speed |", "|---|---|---|" + "---|" * len(ACTIONS) + "---|"]
    for d, lab in lost:
        form = "dep" if lab == "DEP p" else "hk"
        mine = [a for a in actions if a["defect"] == d and a["form"] == form]

        def both(key):
            v = {c: np.nanmean([a[f"{key}_{c}"] for a in mine]) for c in ("normal", "defect")}
            return f"{v['normal']:.2f} -> {v['defect']:.2f}"
        acts = [f"{both(f'share_{a}')}, {both(f'left_right_{a}')}, {both(f'yaw_{a}')}" for a in ACTIONS]
        lines.append(f"| {d} | {lab} | {kept(by[d, lab]):.2f} | " + " | ".join(acts) + f" | {both('speed')} |")
    return lines + [""]


def same_normal_tests(rows: list[dict]) -> list[str]:
    """The (form, paradigm, seed)s whose normal test differs between defects (it must not: the defect starts
    after it)."""
    seen: dict = {}
    for r in rows:
        seen.setdefault((r["form"], r["paradigm"], r["seed"]), set()).add((r["goals_normal"], r["path_m_normal"]))
    return [f"{f} {p} seed {s}" for (f, p, s), v in seen.items() if len(v) > 1]


def plot(path: Path, rows: list[dict], defects, labels, window: str) -> None:
    """Defective goals per defect, a panel per paradigm: the mean with its sd, every run a dot, the normal test's
    mean as a dashed line."""
    by = groups(rows)
    fig, axes = plt.subplots(len(labels), 1, figsize=(10, 2.2 * len(labels) + 0.6), sharex=True, squeeze=False)
    rng = np.random.default_rng(0)                      # the dots' jitter only
    x = np.arange(len(defects))
    for ax, lab in zip(axes[:, 0], labels):
        present = [(i, by[d, lab]) for i, d in enumerate(defects) if (d, lab) in by]
        for i, runs in present:
            g = cell(runs, "goals_defect")
            ax.bar(i, g.mean(), yerr=g.std(ddof=1) if len(g) > 1 else 0, color="tab:red", alpha=0.35, capsize=3)
            ax.plot(i + rng.uniform(-0.2, 0.2, len(g)), g, "o", ms=3, color="tab:red")
        normal = [cell(runs, "goals_normal").mean() for _, runs in present]
        if normal:
            ax.axhline(np.mean(normal), color="tab:green", ls="--", lw=1, label="normal test (mean)")
            ax.legend(loc="upper right", fontsize=7, frameon=False)
        ax.set_ylabel(f"{lab}\ngoals ({window})", fontsize=8)
    axes[-1, 0].set_xticks(x, defects, rotation=30, ha="right", fontsize=8)
    fig.suptitle("Goals in the defective test per defect (bars: mean and sd, dots: runs)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def variant_lines(rows: list[dict], tried: list[dict]) -> list[str]:
    """The variants' runs against the paper's framework, where p lost more than a fifth."""
    if not tried:
        return []
    by, mine = groups(rows), groups(tried)
    lines = ["Changes of the framework tried there (variants.csv): the defective test's goals and the share of the "
             "normal ones kept, the paper's framework -> the variant:", "",
             "| variant | defect | paradigm | defective goals | kept |", "|---|---|---|---|---|"]
    for variant in dict.fromkeys(r["variant"] for r in tried):
        for (d, lab), runs in mine.items():
            runs = [r for r in runs if r["variant"] == variant]
            if runs:
                base = by[d, lab]
                lines.append(f"| {variant} | {d} | {lab} | {mean_sd(cell(base, 'goals_defect'))} -> "
                             f"{mean_sd(cell(runs, 'goals_defect'))} | {kept(base):.2f} -> {kept(runs):.2f} |")
    return lines + ["", *(f"- {k}: {VARIANTS[k][0]}" for k in dict.fromkeys(r["variant"] for r in tried)), ""]


def report(path: Path, args, rows: list[dict], actions: list[dict], wall: float, tried=()) -> None:
    labels = [LABELS[f, p] for f in args.forms for p in FORMS[f][1]]
    differing = same_normal_tests(rows)
    schedule = "the quick schedule" if args.quick else "the paper's schedule"
    lines = ["# The framework across a family of defects", "",
             f"{len(rows)} runs: seeds {args.seeds}, {schedule}, each defect from the defective test's time "
             f"(docs/defects.md); this invocation took {wall:.0f} s (runs already done are not rerun), the runs "
             f"{sum(r['wall_s'] for r in rows):.0f} s of run time between them.", "",
             "Each cell: the defective test's goals, mean +- sd [min, max] (the normal test's mean); kept: the "
             "first over the second; p: two-sided Mann-Whitney U test of the defective against the normal test.",
             "", *table(rows, args.defects, labels), "",
             "The normal test is the same for every defect in each seed (the defect starts after it): "
             + ("so it is in every run." if not differing else f"NOT in {', '.join(differing)}."), "",
             "![goals per defect](goals.png)", "", *behaviour_lines(rows, actions, args.defects),
             *variant_lines(rows, list(tried))]
    write_atomic(path, "\n".join(lines))


def publish(out: Path, rows: list[dict], args, docs_dir: Path = ROOT / "docs") -> None:
    import shutil
    for name in ("results.csv", "behaviour.csv", "goals.png", "variants.csv"):
        if (out / name).exists():
            shutil.copyfile(out / name, docs_dir / f"defects_{name}")
    text = (out / "report.md").read_text().replace("](goals.png)", "](defects_goals.png)")
    write_atomic(docs_dir / "defects_report.md", text)
    docs = docs_dir / "defects.md"
    page = docs.read_text()
    head, _, rest = page.partition(TABLE_START)
    _, _, tail = rest.partition(TABLE_END)
    labels = [LABELS[f, p] for f in args.forms for p in FORMS[f][1]]
    write_atomic(docs, "\n".join([head + TABLE_START, *table(rows, args.defects, labels), TABLE_END]) + tail)
    print("published: docs/defects_results.csv, defects_behaviour.csv, defects_goals.png, defects_report.md and "
          "the table of docs/defects.md")


def main(argv=None) -> int:
    args = parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rows, actions = [], []
    try:
        for form in args.forms:
            runs = sweep(args, form)
            for r in run_all(runs, args.scheduler, args.jobs):
                rows.append({"form": form, "defect": r["swept"]["sim.defect"], **r})
            actions += [effects(args, form, t) for t in runs.tasks if t.paradigm == "p"]
        tried = []
        for variant in args.variants:
            for form in args.forms:
                where = [d for d, f in lost(rows, args.defects) if f == form]
                if where:
                    tried += [{"form": form, "variant": variant, "defect": r["swept"]["sim.defect"], **r}
                              for r in run_all(sweep(args, form, variant, where), args.scheduler, args.jobs)]
    except KeyboardInterrupt:
        print("interrupted: finished runs are kept; rerun the same command to resume", file=sys.stderr)
        return 130
    write_table(args.out / "results.csv", rows, COLUMNS)
    write_table(args.out / "behaviour.csv", actions, list(dict.fromkeys(k for a in actions for k in a)))
    window = test_length(sweep(args, args.forms[0]).config(Task((), "p", args.seeds[0])))
    plot(args.out / "goals.png", rows, args.defects, [LABELS[f, p] for f in args.forms for p in FORMS[f][1]], window)
    if tried:
        write_table(args.out / "variants.csv", tried, ("variant", *COLUMNS))
    report(args.out / "report.md", args, rows, actions, time.perf_counter() - t0, tried)
    print(f"results: {args.out} (results.csv, behaviour.csv, goals.png, report.md{', variants.csv' if tried else ''})")
    if args.publish:
        publish(args.out, rows, args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
