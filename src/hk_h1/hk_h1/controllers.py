"""The controllers a run can choose for H1, by name (the `controller` parameter of the hk_h1 node and section)."""
from __future__ import annotations

from hk_common.config import ConfigError

from .controller import Controller
from .dep import Dep
from .homeokinetic import Homeokinetic
from .sox import Sox

CONTROLLERS: dict[str, type[Controller]] = {"homeokinetic": Homeokinetic, "sox": Sox, "dep": Dep}


def controller_class(name) -> type[Controller]:
    if name not in CONTROLLERS:
        raise ConfigError(f"'controller' must be one of {', '.join(CONTROLLERS)}, got {name!r}")
    return CONTROLLERS[name]
