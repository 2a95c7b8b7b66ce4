"""Finishing a run whose supervisor died (killed hard, or the machine went down): its bag made whole up to its
last whole chunk, its trajectory up to the last step the bag holds whole, its summary saying that the run did not
complete and how far it got, its status and manifest written. Nothing that was recorded is lost: the cut bag file
stays beside the whole one. Imports no rclpy."""
from __future__ import annotations

import json
from pathlib import Path

from hk_common.config import ConfigError
from hk_common.inputs import load_yaml_file

from .bag import BAG_FILE, BagError, recover_bag
from .graph import load_run_config
from .rundir import claim_run_dir, interrupted, now, read_status


def finish_interrupted(run_dir: Path) -> tuple[dict, int | None]:
    """Finish the interrupted run in ``run_dir``; return its summary and the number of messages kept from a bag
    that was cut (None if the bag was whole). ConfigError (nothing changed) if it is not an interrupted run or
    it was killed before it had written its configuration."""
    from .supervisor import Supervisor
    run_dir = Path(run_dir)
    if interrupted(run_dir) is None:
        state = (read_status(run_dir) or {}).get("state", "no status.json")
        said = {"stopped": "it was stopped by a signal and ended whole", "complete": "it is complete",
                "failed": "it failed and ended whole", "interrupted": "it was finished already"}.get(state, state)
        raise ConfigError(f"{run_dir}: not an interrupted run ({said}; status.json: {state}): --finish finishes a "
                          f"run whose supervisor died")
    claim = claim_run_dir(run_dir, resume=True)
    try:
        for name in ("config.yaml", "graph.yaml"):
            if not (run_dir / name).is_file():
                raise ConfigError(f"{run_dir}: its supervisor died before it wrote {name}: nothing was recorded")
        doc = load_yaml_file(run_dir / "config.yaml")
        common, sim = doc["/**"]["ros__parameters"], doc["/**/hk_sim"]["ros__parameters"]
        cfg = load_run_config(run_dir / "config.yaml")
        info = json.loads((run_dir / "graph.json").read_text()) if (run_dir / "graph.json").is_file() else {}
        bag = run_dir / "bag"
        try:
            kept = recover_bag(bag) if (bag / BAG_FILE).is_file() else None
        except BagError:
            kept = None             # a bag cut before its first message: there is no trajectory to write
        sup = Supervisor(cfg, run_dir, run_dir / "graph.yaml", composed="container" in info.get("pids", {}),
                         stepping=common.get("stepping", "lockstep"), steps=sim.get("max_steps"))
        sup.provenance = info.get("node_sources", sup.provenance)
        sup.run_id, sup.isolated = info.get("run_id", ""), info.get("isolated", False)
        if (bag / "metadata.yaml").is_file():
            sup.read_recording()
        finished = now()
        summary = sup.write_outputs(None, complete=False, interrupted={
            k: claim.status.get(k) for k in ("pid", "host", "started")} | {"finished": finished})
    except BaseException:
        claim.release()
        raise
    claim.finish("interrupted", finished=finished, reached_step=summary["steps"] - 1, bag_messages_kept=kept)
    return summary, kept
