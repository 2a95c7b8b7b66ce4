"""The supervisor starts a run only when no first message can be lost, and stops a run that has lost one."""
import pytest

from hk_h2.supervisor import unmatched_outputs

NODES = {"hk_sim", "hk_pre", "hk_h1", "hk_post", "hk_h2"}


def reports(**subscribers):
    inputs = {"hk_sim": "motor_commands", "hk_pre": "wheel_velocities,b", "hk_h1": "sensors_c",
              "hk_post": "motors_c,b", "hk_h2": "pose,wheel_velocities"}
    outputs = {"hk_sim": "wheel_velocities=3,pose=2", "hk_pre": "sensors_c=2", "hk_h1": "motors_c=2,h1_state=1",
               "hk_post": "motor_commands=2", "hk_h2": "b=3,h2_status=1"}
    outputs.update(subscribers)
    return {n: {"inputs": inputs[n], "subscribers": outputs[n]} for n in NODES}


def test_a_fully_matched_graph_may_start():
    assert unmatched_outputs(reports(), NODES) == []


def test_an_output_short_of_a_subscriber_holds_the_start_and_is_named():
    # The simulator's writer has not yet matched the pre-processing's reader: its step 0 would be lost.
    assert unmatched_outputs(reports(hk_sim="wheel_velocities=2,pose=2"), NODES) == [
        "hk_sim's wheel_velocities (2 of 3)"]


def test_a_node_not_heard_from_holds_the_start():
    r = reports()
    del r["hk_h1"]
    assert unmatched_outputs(r, NODES) == ["hk_h1 (no diagnostics yet)"]


def test_paradigm_m_needs_only_the_nodes_it_runs():
    r = {"hk_sim": {"inputs": "motor_commands", "subscribers": "wheel_velocities=2,pose=2"},
         "hk_h2": {"inputs": "pose,wheel_velocities", "subscribers": "motor_commands=2,h2_status=1"}}
    assert unmatched_outputs(r, {"hk_sim", "hk_h2"}) == []


@pytest.mark.timeout(120)
def test_a_hung_node_stops_the_run_with_a_clear_error(tmp_path):
    import contextlib
    import os
    import signal
    import time

    from graph_helpers import running_graph
    with running_graph(tmp_path, 30, "--stall-timeout", "3") as (proc, info, probe):
        os.kill(info["pids"]["hk_h1"], signal.SIGSTOP)          # alive, but it answers nothing
        t0 = time.monotonic()
        code = proc.wait(timeout=30)
        took = time.monotonic() - t0
        with contextlib.suppress(ProcessLookupError):      # (the supervisor has killed it by now)
            os.kill(info["pids"]["hk_h1"], signal.SIGCONT)
    assert code == 1 and took < 3 + 6
    assert "no progress for 3 s" in proc.stderr.read()
    assert (tmp_path / "summary.json").exists()
