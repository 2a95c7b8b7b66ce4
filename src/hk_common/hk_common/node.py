"""The base of the graph's nodes: parameters declared from a core configuration and validated at run time,
publishers and subscriptions of the topic table as CDR bytes, refusals counted, and /diagnostics."""
from __future__ import annotations

import time
from collections.abc import Callable, Sequence

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray, Header

from . import cdr
from .config import ConfigError, FieldSpec, specs, updated
from .joins import STEPPING
from .topics import TOPICS, BadMessage, check, label

# Lock-step needs every message: reliable and keep-all, so a slow reader (a recorder, a probe) makes the writer
# wait instead of losing samples. (Volatile: the supervisor starts the graph only once every endpoint is matched.)
LOCKSTEP_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_ALL,
                          durability=DurabilityPolicy.VOLATILE)


class TopicPublisher:
    """Publishes (step, values) on one topic of the TOPICS table as CDR bytes (see hk_common.cdr)."""

    def __init__(self, node: Node, topic: str):
        self.topic, self.label, self.size = topic, label(topic), len(TOPICS[topic])
        self.pub = node.create_publisher(Float64MultiArray, topic, LOCKSTEP_QOS)

    def send(self, step: int, values) -> None:
        data = (float(step), *map(float, values))
        if len(data) != self.size:
            raise ValueError(f"{self.topic}: {len(data)} entries for layout {self.label}")
        self.pub.publish(cdr.encode(self.label, data))


# -- parameters ---------------------------------------------------------------------------------------------------
_TYPES = {bool: ParameterType.PARAMETER_BOOL, int: ParameterType.PARAMETER_INTEGER,
          float: ParameterType.PARAMETER_DOUBLE, str: ParameterType.PARAMETER_STRING,
          tuple: ParameterType.PARAMETER_DOUBLE_ARRAY, "int_list": ParameterType.PARAMETER_INTEGER_ARRAY}


def _kind(spec: FieldSpec):
    return "int_list" if spec.kind is tuple and spec.elem is int else spec.kind


def descriptor(spec: FieldSpec, read_only: bool = False) -> ParameterDescriptor:
    d = ParameterDescriptor(type=_TYPES[_kind(spec)], description=spec.description, read_only=read_only)
    rng = spec.describe_range()
    if rng:
        d.additional_constraints = rng
    if spec.kind is float and spec.lo is not None and spec.hi is not None:
        d.floating_point_range = [FloatingPointRange(from_value=float(spec.lo), to_value=float(spec.hi), step=0.0)]
    if spec.kind is int and spec.lo is not None and spec.hi is not None:
        d.integer_range = [IntegerRange(from_value=int(spec.lo), to_value=int(spec.hi), step=1)]
    return d


class HkNode(Node):
    """A node over one core configuration: its parameters are declared from the config's fields (descriptions,
    ranges), a run-time change is validated by the core's own rules and refused with the reason, or handed to
    ``on_config``. ``extra`` declares node-only parameters: name -> (default, description[, check]), where
    check(value) returns what is wrong with a value (at start or in a run-time change), or None. ``config_cls`` may
    also be a function of the node-only values that returns the class (a node whose core is chosen by a
    parameter)."""

    def __init__(self, name: str, config_cls, extra: dict | None = None, fixed: Sequence[str] = (), **kwargs):
        super().__init__(name, **kwargs)
        extra = {"seed": (0, "the run's seed; this node's random stream is derived from it"),
                 "stepping": ("lockstep", "lockstep: one message per input and step, in order; realtime: latest "
                                          "values"), **(extra or {})}
        self._fixed = set(fixed) | {"seed", "stepping"}
        self._checks = {key: spec[2] for key, spec in extra.items() if len(spec) > 2}
        for key, (default, text, *_) in extra.items():
            kind = type(default)
            self._declare(key, default, ParameterDescriptor(type=_TYPES[kind], description=text,
                                                            read_only=key in self._fixed))
        self.extra = {key: self._value(key) for key in extra}
        for key, rule in self._checks.items():           # the same rule at start as for a run-time change
            problem = rule(self.extra[key])
            if problem:
                raise SystemExit(f"{self.get_fully_qualified_name()}: '{key}' {problem}, got {self.extra[key]!r}")
        if not isinstance(config_cls, type):
            try:
                config_cls = config_cls(self.extra)
            except ConfigError as err:
                raise SystemExit(f"{self.get_fully_qualified_name()}: bad parameters: {err}") from None
        for spec in specs(config_cls):
            self._declare(spec.name, spec.default, descriptor(spec, read_only=spec.name in self._fixed))
        values = {s.name: self._value(s.name) for s in specs(config_cls)}
        try:
            self.config = updated(config_cls(), values, f"node {name}")
        except ConfigError as err:
            raise SystemExit(f"{self.get_fully_qualified_name()}: bad parameters: {err}") from None
        if self.extra["stepping"] not in STEPPING:
            raise SystemExit(f"{self.get_fully_qualified_name()}: 'stepping' must be one of {', '.join(STEPPING)}")
        self.rejected = 0
        self.last_rejection = ""
        self._last_warning = 0.0
        self._inputs: list[tuple[str, object]] = []
        self.foreign = {}                      # input topic -> most publishers seen on it beyond the one expected
        self.add_on_set_parameters_callback(self._on_set)
        self._outputs: list[TopicPublisher] = []
        self._diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._last_report, self._reported = 0.0, None
        # Wall-clock period: under simulated time the timer would fire 40 times as often.
        self.create_timer(0.25, self._check_graph, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _declare(self, name, default, desc):
        # (An empty list default is declared untyped by rclpy; an override from the parameters file types it.)
        self.declare_parameter(name, list(default) if isinstance(default, tuple) else default, desc)

    def _value(self, name):
        v = self.get_parameter(name).value
        return tuple(v) if isinstance(v, (list, tuple)) or hasattr(v, "tolist") else v

    def _on_set(self, params: list[Parameter]) -> SetParametersResult:
        changes = {p.name: (tuple(p.value) if isinstance(p.value, (list, tuple)) or hasattr(p.value, "tolist")
                            else p.value) for p in params}
        core = {k: v for k, v in changes.items() if k not in self.extra}
        for key, v in changes.items():
            problem = self._checks[key](v) if key in self._checks else None
            if problem:
                return SetParametersResult(successful=False, reason=f"'{key}' {problem}, got {v!r}")
        try:
            new = updated(self.config, core, self.get_name()) if core else self.config
            self.on_config(new, core)
        except (ConfigError, ValueError) as err:
            return SetParametersResult(successful=False, reason=str(err))
        self.config = new
        self.extra.update({k: v for k, v in changes.items() if k in self.extra})
        return SetParametersResult(successful=True)

    def on_config(self, new_config, changes: dict) -> None:
        """Apply a validated change to the core; raise ConfigError to refuse it."""

    def _check_graph(self) -> None:
        """Every input topic must have one publisher (a second one is foreign: in lock-step its messages would
        compete with the graph's for the same steps). The node's diagnostics go out once a second, and at once
        when what they say changes: they also tell the supervisor which inputs this node reads and how many
        subscribers each of its outputs has matched, so that it starts the run only when no first message can be
        lost."""
        for topic, sub in self._inputs:
            extra = sub.get_publisher_count() - 1
            if extra > self.foreign.get(topic, 0):
                self.foreign[topic] = extra
                self.get_logger().warning(
                    f"foreign publisher on {sub.topic_name}: {extra + 1} publishers, the graph has one; its messages "
                    f"are refused only where their steps do not fit, so find and stop it")
        values = {"rejected_messages": self.rejected, "last_rejection": self.last_rejection,
                  "foreign_publishers": sum(self.foreign.values()),
                  "foreign_topics": ",".join(sorted(self.foreign)),
                  "inputs": ",".join(topic for topic, _ in self._inputs),
                  "subscribers": ",".join(f"{p.topic}={p.pub.get_subscription_count()}" for p in self._outputs)}
        now = time.monotonic()
        if values == self._reported and now - self._last_report < 1.0:
            return
        self._reported, self._last_report = values, now
        level = DiagnosticStatus.WARN if self.rejected or self.foreign else DiagnosticStatus.OK
        status = DiagnosticStatus(level=level, name=self.get_fully_qualified_name(), hardware_id="hk",
                                  message="inputs refused or foreign publishers seen" if level else "ok",
                                  values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
        self._diagnostics.publish(DiagnosticArray(header=Header(stamp=self.get_clock().now().to_msg()),
                                                  status=[status]))

    def reject(self, what: str) -> None:
        """Count a bad input and warn, at most once a second."""
        self.rejected += 1
        self.last_rejection = what
        now = time.monotonic()
        if now - self._last_warning > 1.0:
            self._last_warning = now
            self.get_logger().warning(f"rejected ({self.rejected} so far): {what}")

    def reject_if(self, reason: str | None) -> None:
        if reason:
            self.reject(reason)

    def publisher(self, topic: str) -> TopicPublisher:
        pub = TopicPublisher(self, topic)
        self._outputs.append(pub)
        return pub

    def subscribe(self, topic: str, callback: Callable[[int, list[float]], None]):
        """Subscribe to a topic of the TOPICS table (read as CDR bytes: no message objects are built);
        malformed messages are rejected before ``callback``."""
        def on_raw(raw: bytes):
            try:
                step, values = check(topic, cdr.decode(raw))
            except (BadMessage, cdr.CdrError) as err:
                self.reject(str(err))
                return
            callback(step, values)
        sub = self.create_subscription(Float64MultiArray, topic, on_raw, LOCKSTEP_QOS, raw=True)
        self._inputs.append((topic, sub))
        return sub
