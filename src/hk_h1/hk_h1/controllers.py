"""The controllers a run can choose for H1, by name (the `controller` parameter of the hk_h1 node and section)."""
from __future__ import annotations

from dataclasses import dataclass

from hk_common.config import ConfigError, param
from hk_common.node_params import NodeParams

from .controller import Controller
from .cpg import Cpg
from .dep import Dep
from .homeokinetic import Homeokinetic
from .sox import Sox

CONTROLLERS: dict[str, type[Controller]] = {"homeokinetic": Homeokinetic, "sox": Sox, "dep": Dep, "cpg": Cpg}


def controller_class(name) -> type[Controller]:
    if name not in CONTROLLERS:
        raise ConfigError(f"'controller' must be one of {', '.join(CONTROLLERS)}, got {name!r}")
    return CONTROLLERS[name]


@dataclass(frozen=True)
class H1NodeParams(NodeParams):
    """The H1 node's parameters beyond its controller's configuration."""
    state_period: int = param(10, "publish h1_state every this many steps (0: never)", lo=0)
    controller: str = param("homeokinetic", "the controller this node runs", choices=tuple(CONTROLLERS),
                            read_only=True)
    h1_state_out: str = param("", "where to save the controller's state at shutdown (empty: not saved)",
                              read_only=True)
    learn_flag: bool = param(False, "also join the topic learn (the framework's learning hold, hk_prepost.hold) and "
                             "act without learning at the steps it says 0; a run sets it from hk_pre's "
                             "learning_hold", read_only=True)
