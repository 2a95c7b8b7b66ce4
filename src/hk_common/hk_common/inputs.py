"""Reading the files and values a user hands the project (parameters files, graph descriptions, Q-tables,
policies, YAML in flags), bounded so that no input can hang or exhaust a run before it starts. Imports no rclpy.

PyYAML's safe loader builds no objects from tags, but it follows aliases (a 2 KB "billion laughs" file expands to
billions of values when anything walks it), recurses once per nesting level (a 2000-deep list raises
RecursionError) and reads whatever it is given. Here a document is refused, with a ConfigError naming the file,
when it is not a regular file, larger than MAX_BYTES, not UTF-8, nested deeper than MAX_DEPTH, uses more than
MAX_ALIASES aliases or would hold more than MAX_NODES values with its aliases expanded. Floats are read as
YAML 1.2 and ROS 2's parameter files read them: ``1e-2`` is a number (YAML 1.1, PyYAML's default, wants a dot in
the mantissa and reads it as a string).
"""
from __future__ import annotations

import json
import os
import re
import stat
from pathlib import Path

import yaml

from .config import ConfigError

MAX_BYTES = 1 << 20         # a parameters file of the project is a few KB
MAX_DEPTH = 50
MAX_ALIASES = 100
MAX_NODES = 100_000         # values of the document with every alias expanded

_FLOAT_1_2 = re.compile(r"""^[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?$
                            |^[-+]?\.(?:inf|Inf|INF)$|^\.(?:nan|NaN|NAN)$""", re.X)


class _BoundedLoader(yaml.SafeLoader):
    """The safe loader with a budget of aliases, of values once they are expanded and of nesting depth, and
    YAML 1.2's floats."""

    def __init__(self, stream):
        super().__init__(stream)
        self.aliases = self.depth = 0
        self.sizes: dict[int, int] = {}         # node id -> its values with aliases expanded

    def compose_node(self, parent, index):
        alias = self.check_event(yaml.AliasEvent)
        if alias:
            self.aliases += 1
            if self.aliases > MAX_ALIASES:
                raise _Refused(f"more than {MAX_ALIASES} aliases")
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise _Refused(f"nested deeper than {MAX_DEPTH} levels")
        try:
            node = super().compose_node(parent, index)
        finally:
            self.depth -= 1
        if not alias:                           # an alias is its anchor's node, already counted
            if isinstance(node, yaml.SequenceNode):
                size = 1 + sum(self.sizes[id(child)] for child in node.value)
            elif isinstance(node, yaml.MappingNode):
                size = 1 + sum(self.sizes[id(k)] + self.sizes[id(v)] for k, v in node.value)
            else:
                size = 1
            if size > MAX_NODES:
                raise _Refused(f"more than {MAX_NODES} values with its aliases expanded (an alias bomb?)")
            self.sizes[id(node)] = size
        return node


# An integer keeps its own resolver (it is tried first and matches only digits); everything else that YAML 1.2
# calls a float is one.
_BoundedLoader.yaml_implicit_resolvers = {k: [r for r in v if r[0] != "tag:yaml.org,2002:float"]
                                          for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_BoundedLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_1_2, list("-+0123456789."))


def _construct_float(loader, node):
    text = loader.construct_scalar(node)
    try:
        return float(text.replace("_", ""))
    except ValueError:                  # .inf, .nan and their spellings
        return yaml.SafeLoader.construct_yaml_float(loader, node)


_BoundedLoader.add_constructor("tag:yaml.org,2002:float", _construct_float)


class _Refused(yaml.YAMLError):
    """A document beyond the loader's budget."""


def parse_yaml(text: str, where: str):
    """The document in ``text`` (from ``where``, for the message), within the budget; ConfigError otherwise."""
    if len(text) > MAX_BYTES:
        raise ConfigError(f"{where}: larger than {MAX_BYTES} bytes")
    try:
        return yaml.load(text, Loader=_BoundedLoader)
    except _Refused as err:
        raise ConfigError(f"{where}: refused: {err}") from None
    except yaml.YAMLError as err:               # (PyYAML's message spans lines: one line, as every error here)
        said = " ".join(str(err).split()).replace('in "<unicode string>", ', "at ")      # (where names the file)
        raise ConfigError(f"{where}: malformed YAML: {said}") from None
    except RecursionError:
        raise ConfigError(f"{where}: refused: nested too deeply") from None


def read_regular(path: str | Path, what: str, max_bytes: int = MAX_BYTES) -> bytes:
    """The bytes of the regular file at ``path`` (a FIFO, a device or a directory would block, never end or
    fail late), at most ``max_bytes``; ConfigError naming ``what`` and the path otherwise."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as err:
        raise ConfigError(f"{what} {path}: cannot read: {err.strerror}") from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode):
        os.close(fd)
        raise ConfigError(f"{what} {path}: not a regular file")
    with os.fdopen(fd, "rb") as f:
        if info.st_size > max_bytes:
            raise ConfigError(f"{what} {path}: larger than {max_bytes} bytes ({info.st_size})")
        data = f.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise ConfigError(f"{what} {path}: larger than {max_bytes} bytes")
    return data


def read_text(path: str | Path, what: str, max_bytes: int = MAX_BYTES) -> str:
    """The UTF-8 text of the regular file at ``path`` (read_regular); ConfigError otherwise."""
    try:
        return read_regular(path, what, max_bytes).decode("utf-8")
    except UnicodeDecodeError as err:
        raise ConfigError(f"{what} {path}: not UTF-8 (byte {err.start})") from None


def load_yaml_file(path: str | Path, what: str = "parameters file"):
    """The YAML document of the file at ``path``, read and parsed within the budget; ConfigError otherwise."""
    return parse_yaml(read_text(path, what), f"{what} {path}")


def load_json_file(path: str | Path, what: str, max_bytes: int = MAX_BYTES):
    """The JSON document of the regular file at ``path``, at most ``max_bytes``, UTF-8; ConfigError otherwise."""
    text = read_text(path, what, max_bytes)
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise ConfigError(f"{what} {path}: malformed JSON: {err}") from None
    except RecursionError:
        raise ConfigError(f"{what} {path}: refused: nested too deeply") from None
