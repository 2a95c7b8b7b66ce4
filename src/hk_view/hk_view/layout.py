"""The Foxglove layout of a run, live or recorded (docs/foxglove_layout.json), made with foxglove-sdk's layout
classes: the 3D scene following the robot, and plots of x^R, b, y^R, H1's E and C, the goals reached and the
phase. Imports no rclpy.

    .venv/bin/python -m hk_view.layout [FILE] [--namespace /hk] [--robot BODY]   # writes it (default: to stdout)

The plots name the robot's motors (the Nimm4's by default; `--robot hexapod` for config/hexapod.yaml's runs).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import foxglove.layouts as fl

from hk_common.schedule import PHASES
from hk_common.topics import topic_table
from hk_sim.bodies import BODIES, body_class
from hk_sim.bodies.nimm4 import Nimm4

from .scene import ROBOT_FRAME, SCHEMAS, WORLD_FRAME


def _plot(title: str, namespace: str, table: dict, entries: list[tuple[str, str]]) -> fl.PlotPanel:
    """A plot of (topic, entry) pairs, each entry found in its topic's layout (data[0] is the step)."""
    paths = [fl.PlotSeries(value=f"{namespace}/{topic}.data[{table[topic].index(entry)}]", label=entry)
             for topic, entry in entries]
    return fl.PlotPanel(title=title, config=fl.PlotConfig(paths=paths, show_legend=True))


def layout(namespace: str = "/hk", motors=Nimm4.MOTORS) -> fl.Layout:
    table = topic_table(motors)
    scene = fl.ThreeDeePanel(title="arena", config=fl.ThreeDeeConfig(
        follow_tf=ROBOT_FRAME, fixed_frame=WORLD_FRAME, follow_mode="follow-position",
        topics={f"{namespace}/{name}": fl.BaseRendererSceneUpdateTopicSettings(visible=True)
                for name, schema in SCHEMAS.items() if schema.__name__ == "SceneUpdate"},
        camera_state=fl.ThreeDeeCameraState(distance=30.0, perspective=True, phi=40.0, theta_offset=0.0)))
    plots = [
        _plot("x^R: wheel velocities", namespace, table, [("wheel_velocities", m) for m in motors]),
        _plot("b", namespace, table, [("b", f"b_{m}") for m in motors]),
        _plot("y^R: motor commands", namespace, table, [("motor_commands", m) for m in motors]),
        _plot("H1: E and C", namespace, table, [("h1_state", "E")] + [("h1_state", f"C_{m}") for m in motors]),
        _plot("goals reached", namespace, table,
              [("task", k) for k in ("reached_normal", "reached_defect", "reached_other")]),
        _plot(f"H2's phase ({', '.join(f'{i} {name}' for i, name in enumerate(PHASES))}) and the active goal",
              namespace, table,
              [("h2_status", "phase"), ("task", "active_goal")]),
    ]
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=3, content=scene),
        fl.SplitItem(proportion=2, content=fl.SplitContainer(
            direction="column", items=[fl.SplitItem(content=p) for p in plots]))]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file", nargs="?", type=Path, help="where to write the layout (JSON); default stdout")
    ap.add_argument("--namespace", default="/hk", help="the graph's namespace (default /hk)")
    ap.add_argument("--robot", default="nimm4", choices=sorted(BODIES), help="whose motors the plots show "
                    "(the run's `robot`; default nimm4)")
    args = ap.parse_args(argv)
    if not args.namespace.startswith("/"):
        print("error: --namespace must be absolute, such as /hk", file=sys.stderr)
        return 2
    made = layout(args.namespace.rstrip("/"), body_class(args.robot).MOTORS)
    text = json.dumps(json.loads(made.to_json()), indent=1) + "\n"
    if args.file is None:
        sys.stdout.write(text)
    else:
        args.file.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
