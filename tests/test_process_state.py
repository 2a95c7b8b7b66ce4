"""A run gives back what it changed in its process: two runs in one process leave its environment and signal
handlers as they were."""
import json
import os
import signal

import pytest

from hk_bringup.process_state import SIGNALS, kept


def test_kept_restores_variables_and_handlers_even_after_an_error():
    os.environ.pop("HK_TEST_UNSET", None)
    os.environ["HK_TEST_SET"] = "before"
    handlers = {s: signal.getsignal(s) for s in SIGNALS}
    with pytest.raises(RuntimeError), kept(("HK_TEST_UNSET", "HK_TEST_SET")):
        os.environ["HK_TEST_UNSET"], os.environ["HK_TEST_SET"] = "x", "y"
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        raise RuntimeError
    assert "HK_TEST_UNSET" not in os.environ and os.environ.pop("HK_TEST_SET") == "before"
    assert {s: signal.getsignal(s) for s in SIGNALS} == handlers


@pytest.mark.graph
@pytest.mark.timeout(240)
def test_two_runs_in_one_process_leave_its_environment_and_signal_handlers_as_they_were(tmp_path):
    import run_graph
    env, handlers = dict(os.environ), {s: signal.getsignal(s) for s in SIGNALS}
    for i in (1, 2):
        assert run_graph.main(["--steps", "30", "--quiet", "--no-figure", "--run-dir", str(tmp_path / f"r{i}")]) == 0
        assert json.loads((tmp_path / f"r{i}" / "summary.json").read_text())["steps"] == 30
        assert dict(os.environ) == env
        assert {s: signal.getsignal(s) for s in SIGNALS} == handlers
