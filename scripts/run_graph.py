#!/usr/bin/env python3
"""Run one experiment through the ROS 2 node graph and write its run directory.

With no argument it runs the paper's framework (paradigm p, config/paper.yaml) once, each node in its own process,
in lock-step, and tells you where the results are: the run directory (the README's "A run directory" names
every file it holds).

Exit status: 0 done, 1 the graph failed (a node died, discovery timed out) or --verify found a difference, 2 bad
configuration (or a run directory in use or holding another run), 130 stopped by a signal (Ctrl-C, SIGTERM).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from functools import partial
from pathlib import Path

from hk_bringup.bag import BAG_FILE
from hk_bringup.finishing import finish_interrupted
from hk_bringup.graph import steers_a_robot, users_sections
from hk_bringup.manifest import ManifestError, check_manifest, project_version, sha256
from hk_bringup.params import QUICK, load_experiment
from hk_bringup.processes import MAX_DOMAIN_ID
from hk_bringup.readiness import parse_wait_for
from hk_bringup.results import first_difference
from hk_bringup.rundir import LOCK, claim_run_dir, read_status, refuse_interrupted
from hk_bringup.supervisor import GraphError, Supervisor
from hk_bringup.video import make_video
from hk_bringup.without import FEATURES, parse_without
from hk_common.config import ConfigError, build
from hk_common.inputs import load_yaml_file
from hk_common.paradigms import PARADIGMS
from hk_sim.config import SimNodeParams
from hk_view.serving import DEFAULT_HOST, DEFAULT_PORT

ROOT = Path(__file__).resolve().parents[1]


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "paper.yaml",
                    help="experiment parameters file (ROS 2 --params-file format); default config/paper.yaml")
    ap.add_argument("--graph", type=Path, default=ROOT / "config" / "graph.yaml",
                    help="graph description: which node runs from which module; default config/graph.yaml")
    ap.add_argument("--paradigm", choices=tuple(PARADIGMS), help="run the config with the paper's paradigm NAME "
                    "in place of its own, with the H2 settings the name implies (m: learning off; p: learning on): "
                    + "; ".join(f"{name}: {paradigm.description}" for name, paradigm in PARADIGMS.items()))
    ap.add_argument("--seed", type=int, help="override the config's seed")
    ap.add_argument("--quick", action="store_true", help="the quick schedule: the paper's phases, each much "
                    "shorter (H1 alone 20 s, learning to 60 s, tests of 60 s at 90 s and 160 s, the defect at 155 s): "
                    "220 simulated seconds that count goals in both tests: enough to see everything work, too short "
                    "to show the paper's results (its tests last ten minutes)")
    ap.add_argument("--no-defect", action="store_true", help="no defect at all: the defective test runs on the body "
                    "as it is (on a robot, its wheels wired as they are)")
    ap.add_argument("--steps", type=int, help="stop after this many control steps; one step is 0.1 s of simulated "
                    "time (default: the whole schedule, 19600 steps = 1960 s)")
    ap.add_argument("--composed", action="store_true", help="all nodes in one process on one executor")
    ap.add_argument("--realtime", action="store_true", help="step at wall-clock rate instead of lock-step")
    ap.add_argument("--factor", type=float, help="with --realtime: simulated s per wall-clock s (default 1; "
                    "hkros2.py param set /hk/hk_sim realtime_factor changes it during the run)")
    ap.add_argument("--gui", action="store_true", help="open the pybullet window (needs a display; best with "
                    "--realtime)")
    ap.add_argument("--video", type=Path, metavar="FILE", help="after the run, render it to this video file "
                    "(.mp4, drawn from the trajectory, no display needed; see scripts/render_video.py)")
    ap.add_argument("--domain-id", type=int, help="ROS_DOMAIN_ID of the graph (default: first free from 100)")
    ap.add_argument("--run-dir", type=Path, help="where to write the run (default runs/<time>_<config>_<paradigm>"
                    "_s<seed>[_quick], or <time>_rerun_<name>, <time>_verify_<name>); it must be new or empty")
    ap.add_argument("--overwrite", action="store_true", help="replace the run already in --run-dir (its files "
                    "are removed first)")
    ap.add_argument("--discovery-timeout", type=float, default=30.0, help="seconds to wait for all nodes")
    ap.add_argument("--stall-timeout", type=float, default=30.0, help="lock-step: stop a run that advances no "
                    "step for this many seconds (a node hangs or a message was lost)")
    ap.add_argument("--wait-for", action="append", default=[], metavar="PATTERN[=N]",
                    help="lock-step: start only once N (default 1) subscribers from outside the graph have matched "
                    "every topic matching PATTERN (e.g. '*' or 'pose=2'), so that an observer started before the "
                    "run sees step 0; repeatable")
    ap.add_argument("--foxglove", type=int, nargs="?", const=DEFAULT_PORT, metavar="PORT",
                    help=f"serve a live view of the run for Foxglove on ws://HOST:PORT (default port {DEFAULT_PORT}; "
                    "import docs/foxglove_layout.json there once)")
    ap.add_argument("--foxglove-host", metavar="HOST", help=f"with --foxglove: the address to listen on (default "
                    f"{DEFAULT_HOST}, this machine only; 0.0.0.0 for every interface)")
    ap.add_argument("--rerun", type=Path, metavar="RUN_DIR", help="run again what RUN_DIR ran: its config.yaml, "
                    "graph.yaml, kept copies of users' nodes, steps and stepping (same seed and nodes: the same "
                    "trajectory), once its files are checked against its manifest; then say whether the new "
                    "trajectory.csv is identical; give --run-dir for the new run")
    ap.add_argument("--as-is", action="store_true", help="with --rerun or --verify: run what RUN_DIR holds now, "
                    "even where it differs from its manifest or has none")
    ap.add_argument("--verify", type=Path, metavar="RUN_DIR", help="--rerun RUN_DIR (into --run-dir, default "
                    "runs/<time>_verify_<name>), and exit 0 only if RUN_DIR's files are what its manifest says and the "
                    "new trajectory.csv is identical byte for byte; 1 otherwise")
    ap.add_argument("--finish", type=Path, metavar="RUN_DIR", help="finish a run whose supervisor died (killed, "
                    "or the machine went down): its bag made whole, trajectory.csv up to the last step it holds "
                    "whole, summary.json (complete: false) and its manifest")
    ap.add_argument("--no-figure", action="store_true", help="leave trace.png out (its drawing costs about a "
                    "second at the end of a run)")
    ap.add_argument("--without", metavar="NAME[,NAME]", help="for measuring what a guarantee costs: run without "
                    f"it ({', '.join(FEATURES)}); summary.json lists them (without)")
    ap.add_argument("--quiet", action="store_true", help="no progress lines: only where the results are (and a "
                    "rerun's verdict)")
    return ap.parse_args(argv)


def rerun_args(args) -> None:
    """Set the flags that repeat the run in ``args.rerun`` (a run directory: check_recorded)."""
    run = args.rerun
    doc = load_yaml_file(run / "config.yaml")
    try:
        common, sim = doc["/**"]["ros__parameters"], doc["/**/hk_sim"]["ros__parameters"]
    except (KeyError, TypeError):
        raise ConfigError(f"--rerun {run}: config.yaml has no /** and /**/hk_sim parameters") from None
    args.config, args.graph = run / "config.yaml", run / "graph.yaml"
    args.steps = args.steps or sim.get("max_steps") or None
    state = (read_status(run) or {}).get("state")
    if state in ("stopped", "failed") and (run / "summary.json").is_file():
        reached = json.loads((run / "summary.json").read_text())["steps"]       # a stopped run's steps, not its plan
        if args.steps is None or reached < args.steps:
            print(f"note: {run} was {state} after {reached} steps (status.json): the rerun runs those {reached}",
                  file=sys.stderr)
            args.steps = reached
    args.realtime = args.realtime or common.get("stepping") == "realtime"
    if args.realtime and args.factor is None:
        args.factor = sim.get("realtime_factor")


def check_recorded(run: Path, as_is: bool, flag: str = "--rerun") -> None:
    """That ``run`` is what it ran: a run directory, not interrupted, its files those of its manifest, its
    executables those it recorded; ManifestError naming the first that is not (with ``as_is``, a warning on
    stderr), ConfigError if it is not a finished run directory."""
    for name in ("config.yaml", "graph.yaml"):
        if not (run / name).is_file():
            raise ConfigError(f"{flag} {run}: no {name} (not a run directory of run_graph.py)")
    refuse_interrupted(run)
    warn = partial(print, file=sys.stderr)
    try:
        manifest, added = check_manifest(run, leave_out=(LOCK,))
        info = json.loads((run / "graph.json").read_text()) if (run / "graph.json").is_file() else {}
        for node in info.get("node_sources", []):       # a user's node the run did not keep a copy of
            if node.get("stock") or "copied_from" in node or not node.get("sha256"):
                continue
            path = node.get("file")
            if not path or not Path(path).is_file() or sha256(Path(path)) != node["sha256"]:
                raise ManifestError(f"node {node['name']}: {path} is not what the run ran (its sha256 is not the "
                                    f"recorded one, or it is gone)")
    except ManifestError as err:
        if not as_is:
            raise
        warn(f"warning: {err}; running what is there now (--as-is)")
        return
    if added:
        warn(f"note: {len(added)} file(s) added to {run} since the run ({', '.join(added[:3])}"
             f"{', ...' if len(added) > 3 else ''}): not part of it")
    if manifest["project"] != project_version():
        warn(f"note: the run was made by the project at {manifest['project']}, this is {project_version()}")


def check_flags(args) -> None:
    """ConfigError for a flag out of range (NaN or infinite timeouts would turn the hang detection off), or one
    that cannot work here."""
    for flag, value in (("--stall-timeout", args.stall_timeout), ("--discovery-timeout", args.discovery_timeout)):
        if not (math.isfinite(value) and value > 0):
            raise ConfigError(f"{flag} must be a positive number of seconds, got {value}")
    if args.domain_id is not None and not 0 <= args.domain_id <= MAX_DOMAIN_ID:
        raise ConfigError(f"--domain-id must be in 0..{MAX_DOMAIN_ID} (ROS 2 with Fast DDS), got {args.domain_id}")
    if args.factor is not None:
        build(SimNodeParams, {"realtime_factor": args.factor}, "--factor")
    if args.gui and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise ConfigError("--gui opens pybullet's window, which needs a display (DISPLAY is not set): leave it out, "
                          "or watch with --foxglove, or render with --video FILE")


def finish(run_dir: Path, say) -> int:
    try:
        summary, kept = finish_interrupted(run_dir)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    bag = "whole" if kept is None else f"made whole ({kept} messages kept; the cut file is bag/{BAG_FILE}.cut)"
    say(f"finished {run_dir}: the run had reached step {summary['steps'] - 1} ({', '.join(summary['stages'])}); "
        f"bag {bag}; trajectory.csv, summary.json (complete: false), status.json and manifest.json written")
    return 0


def main(argv=None) -> int:
    args = parse_args(argv)
    say = (lambda line: None) if args.quiet else (lambda line: print(line, flush=True))
    if args.finish:
        return finish(args.finish, say)
    if args.verify:
        if args.rerun:
            print("error: --verify RUN_DIR reruns RUN_DIR: leave --rerun out", file=sys.stderr)
            return 2
        args.rerun = args.verify
    try:
        if args.rerun:
            try:
                check_recorded(args.rerun, args.as_is, "--verify" if args.verify else "--rerun")
            except ManifestError as err:
                if args.verify:
                    print(f"verify: {err}", file=sys.stderr)
                    return 1
                raise ConfigError(f"--rerun {args.rerun}: {err}; add --as-is to run what is there now") from None
            rerun_args(args)
        overrides = {"seed": args.seed} if args.seed is not None else {}
        cfg = load_experiment(args.config, swapped=users_sections(args.graph), paradigm=args.paradigm, **overrides)
        if args.quick:
            cfg = cfg.with_changes(**QUICK)
        if args.no_defect:
            cfg = cfg.with_changes(sim={"defect_time": -1.0})
        if args.steps is not None and args.steps < 1:
            raise ConfigError("--steps must be positive")
        if args.factor is not None and not args.realtime:
            raise ConfigError("--factor sets the pace of --realtime stepping; lock-step runs as fast as it can: "
                              "add --realtime, or leave --factor out")
        check_flags(args)
        if args.gui and cfg.sim.engine != "pybullet":
            raise ConfigError(f"--gui opens pybullet's window, and the run simulates in {cfg.sim.engine}: watch it "
                              f"with --foxglove, or render it with --video FILE")
        if steers_a_robot(args.graph):
            for flag, given in (("--factor", args.factor is not None), ("--gui", args.gui)):
                if given:
                    raise ConfigError(f"{flag} is the simulator's, and {args.graph} steers a robot, which keeps its "
                                      f"own pace and has no window (a simulated robot's speed is its own parameter, "
                                      f"as real_time_factor of hk_mujoco.node in config/mujoco_graph.yaml): leave "
                                      f"{flag} out")
        try:
            wait_for = tuple(parse_wait_for(w) for w in args.wait_for)
        except ValueError as err:
            raise ConfigError(str(err)) from None
        if args.foxglove_host is not None and args.foxglove is None:
            raise ConfigError("--foxglove-host is the address of the live view: add --foxglove [PORT]")
        viewer = None if args.foxglove is None else (args.foxglove_host or DEFAULT_HOST, args.foxglove)
        if args.rerun:
            label = f"{'verify' if args.verify else 'rerun'}_{args.rerun.resolve().name}"
        else:
            label = f"{Path(args.config).stem}_{cfg.paradigm}_s{cfg.seed}{'_quick' if args.quick else ''}"
        run_dir = args.run_dir or ROOT / "runs" / f"{time.strftime('%Y%m%d-%H%M%S')}_{label}"
        sup = Supervisor(cfg, run_dir, args.graph, composed=args.composed,
                         stepping="realtime" if args.realtime else "lockstep", realtime_factor=args.factor or 1.0,
                         domain_id=args.domain_id, discovery_timeout=args.discovery_timeout, progress=say,
                         steps=args.steps, gui=args.gui, stall_timeout=args.stall_timeout, wait_for=wait_for,
                         viewer=viewer, figure=not args.no_figure,
                         without=parse_without(args.without) if args.without is not None else ())
        claim = claim_run_dir(run_dir, args.overwrite)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    say(f"paradigm {cfg.paradigm}, seed {cfg.seed}: {sup.steps} steps ({sup.steps * cfg.sim.control_dt:.0f} s "
        f"{'on the robot' if sup.robot else 'simulated'}) -> {run_dir}")
    if sup.robot and cfg.sim.defect_time >= 0:
        motor = cfg.sim.defect_motor
        say(f"on the robot: the defect {cfg.sim.defect!r} on motor {motor} ({cfg.motors[motor]}) from "
            f"{cfg.sim.defect_time:g} s, for the defective test: the bridge applies it to that motor's command and "
            f"reading (--no-defect leaves it out)")
    try:
        summary = sup.run()
    except GraphError as err:
        claim.finish("failed", error=str(err))
        print(f"error: {err}", file=sys.stderr)
        print(f"partial results and node logs: {run_dir}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        claim.finish("stopped", error="stopped by a signal")
        print(f"stopped by a signal (status.json: stopped): what was recorded so far is in {run_dir}, its files "
              f"whole (it needs no --finish); --verify {run_dir} reruns the steps it reached", file=sys.stderr)
        return 130
    except OSError as err:                      # a full or failing disk: the run's files are incomplete
        try:
            claim.finish("failed", error=f"cannot write {err.filename}: {err.strerror or err}")
        except OSError:
            pass                                # (the status says running: the run reads as interrupted)
        print(f"error: cannot write {err.filename or run_dir}: {err.strerror or err}; the run is not complete",
              file=sys.stderr)
        return 1
    claim.finish("complete")
    goals = [f"{summary[f'goals_{w}']} in the {'normal' if w == 'normal' else 'defective'} test"
             + ("" if seen == "complete" else " (so far)")
             for w, seen in summary["test_windows"].items() if seen != "not reached"]
    say(f"done in {summary['wall_s']:.1f} s ({', '.join(summary['stages'])}): "
        + (f"goals {', '.join(goals)}" if goals else "no test window reached, so no goals counted"))
    print(f"results: {run_dir} (summary.json, trajectory.csv, {'' if args.no_figure else 'trace.png, '}bag/, "
          f"manifest.json)", flush=True)          # (--quiet too: where the run went is its one line)
    if args.video:
        frames = make_video(run_dir, args.video)
        say(f"video: {args.video} ({frames} frames)")
    if args.rerun:                              # (the verdict is the rerun's result: --quiet prints it too)
        differs = first_difference(args.rerun / "trajectory.csv", run_dir / "trajectory.csv")
        if differs is not None:
            print(f"rerun: trajectory.csv differs from {args.rerun}'s {differs}", file=sys.stderr)
            return 1 if args.verify else 0
        print(f"rerun: trajectory.csv identical to {args.rerun}'s ({summary['steps']} steps)"
              + (f"; {args.verify} verified: its files are its manifest's" if args.verify else ""), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
