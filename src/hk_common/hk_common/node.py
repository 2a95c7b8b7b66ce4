"""The base of the graph's nodes: parameters declared from a core configuration and validated at run time,
publishers and subscriptions of the topic table as CDR bytes, refusals counted, and /diagnostics."""
from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray, Header

from . import cdr, intra
from .config import ConfigError, FieldSpec, build, resolved, specs, updated
from .node_params import NodeParams
from .task import TaskConfig
from .topics import BadMessage, label, reader, topic_table

# Lock-step needs every message: reliable and keep-all, so a slow reader (a recorder, a probe) makes the writer
# wait instead of losing samples. (Volatile: the supervisor starts the graph only once every endpoint is matched.)
LOCKSTEP_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_ALL,
                          durability=DurabilityPolicy.VOLATILE)
# The standard views (hk_sim.views): reliable as ROS tools subscribe by default, but keep-last, so that a reader
# that falls behind loses the oldest messages instead of holding the writer; deep enough that the recorder, which
# takes every message, keeps up under load: 1000 steps (at 100 it lost a step with both cores busy; a writer
# holds that many only while a reader lags, about 1 MB).
VIEW_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=1000,
                      durability=DurabilityPolicy.VOLATILE)
# What is sent when it changes (robot_description as robot_state_publisher sends it, the markers): the newest
# message kept for every late joiner.
LATCHED_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=1,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)


class TopicPublisher:
    """Publishes (step, values) on one topic of the topic table as CDR bytes (see hk_common.cdr)."""

    def __init__(self, node: Node, topic: str, layout):
        self.topic, self.label, self.size = topic, label(layout), len(layout)
        self.pub = node.create_publisher(Float64MultiArray, topic, LOCKSTEP_QOS)
        self._publish = intra.raw_publish(self.pub)

    def send(self, step: int, values) -> None:
        # (A numpy array's numbers as floats at once: packing its scalars one by one costs twice the message.)
        data = (step, *(values.tolist() if hasattr(values, "tolist") else values))
        if len(data) != self.size:
            raise ValueError(f"{self.topic}: {len(data)} entries for layout {self.label}")
        self._publish(cdr.encode(self.label, data))


# -- parameters ---------------------------------------------------------------------------------------------------
_TYPES = {bool: ParameterType.PARAMETER_BOOL, int: ParameterType.PARAMETER_INTEGER,
          float: ParameterType.PARAMETER_DOUBLE, str: ParameterType.PARAMETER_STRING,
          tuple: ParameterType.PARAMETER_DOUBLE_ARRAY, "int_list": ParameterType.PARAMETER_INTEGER_ARRAY,
          "str_list": ParameterType.PARAMETER_STRING_ARRAY}


def _kind(spec: FieldSpec):
    if spec.kind is tuple and spec.elem is not float:
        return f"{spec.elem.__name__}_list"
    return spec.kind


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


def _value(parameter: Parameter):
    """A parameter's value as the configuration classes take it (arrays as tuples)."""
    v = parameter.value
    return tuple(v) if isinstance(v, (list, tuple)) or hasattr(v, "tolist") else v


def _params_files(args) -> list[str]:
    """The --params-file arguments among a node's ROS arguments."""
    return [b for a, b in zip(args, args[1:]) if a == "--params-file"]


class HkNode(Node):
    """A node over one core configuration: its parameters are declared from the config's fields (descriptions,
    ranges, read-only), a run-time change is validated by the core's own rules and refused with the reason, or
    handed to ``on_config``. The node-only parameters are declared the same way from ``params_cls`` (NodeParams or
    a subclass), and with ``task`` the shared goal task's (hk_common.task.TaskConfig, changes to ``on_task``).
    ``config_cls`` may also be a function of the node-only parameters that returns the class (a node whose core
    is chosen by a parameter); ``fixed`` names core keys that a node cannot change at run time."""

    def __init__(self, name: str, config_cls, params_cls: type = NodeParams, task: bool = False,
                 fixed: Sequence[str] = (), **kwargs):
        super().__init__(name, **kwargs)
        self._params_files = _params_files(kwargs.get("cli_args") or sys.argv)
        self._announced = False
        self._fixed = set(fixed)
        self.params = self._declare_section(params_cls)
        if not self.params.motors:
            raise SystemExit(f"{self.get_fully_qualified_name()}: 'motors' is empty: give the robot's motor names "
                             f"(the run's parameters file sets them under /**)")
        self.topics = topic_table(self.params.motors, hold=True)      # (every layout a node may use)
        if not isinstance(config_cls, type):
            try:
                config_cls = config_cls(self.params)
            except ConfigError as err:
                raise SystemExit(f"{self.get_fully_qualified_name()}: bad parameters: {err}") from None
        self.config = self._declare_section(config_cls)
        self.task = self._declare_section(TaskConfig) if task else None
        self._owner = {s.name: section for section in ("params", "config", "task")
                       if getattr(self, section) is not None for s in specs(type(getattr(self, section)))}
        self.rejected = 0
        self.last_rejection = ""
        self.last_step = -1                    # the newest step of any input (a parameter change is logged with it)
        self._last_warning = 0.0
        self._inputs: list[tuple[str, object]] = []
        self.foreign = {}                      # input topic -> most publishers seen on it beyond the one expected
        self.add_on_set_parameters_callback(self._on_set)
        self._outputs: list[TopicPublisher] = []
        self._diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._last_report, self._reported = 0.0, None
        # Wall-clock period: under simulated time the timer would fire 40 times as often.
        self.create_timer(0.25, self._check_graph, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _declare_section(self, cls):
        """Declare the fields of configuration class ``cls`` and return its validated instance. A class with a
        DISCRIMINATOR (hk_common.config.resolved) has that key declared first: its value says which fields follow."""
        values = {}
        where = f"node {self.get_name()}"
        try:
            key = getattr(cls, "DISCRIMINATOR", None)
            if key is not None:
                values[key] = self._declare(next(s for s in specs(cls) if s.name == key))
                cls = resolved(cls, values, where)
            for spec in specs(cls):
                if spec.name not in values:
                    values[spec.name] = self._declare(spec)
            return build(cls, values, where)
        except ConfigError as err:
            raise SystemExit(f"{self.get_fully_qualified_name()}: bad parameters: {err}") from None

    def _declare(self, spec):
        """Declare one parameter from its configuration field; its value."""
        read_only = spec.read_only or spec.name in self._fixed
        default = list(spec.default) if isinstance(spec.default, tuple) else spec.default
        try:
            return _value(self.declare_parameter(spec.name, default, descriptor(spec, read_only)))
        except InvalidParameterTypeException:
            # rclpy types an empty list default as bytes, which an override of another type contradicts:
            # declare the type alone, and the override sets the value.
            kind = Parameter.Type(_TYPES[_kind(spec)])
            return _value(self.declare_parameter(spec.name, kind, descriptor(spec, read_only)))

    def _on_set(self, params: list[Parameter]) -> SetParametersResult:
        grouped: dict[str, dict] = {}
        for p in params:
            if p.name in self._owner:                 # (rclpy's own, such as use_sim_time, are rclpy's to check)
                grouped.setdefault(self._owner[p.name], {})[p.name] = _value(p)
        try:
            new = {section: updated(getattr(self, section), changes, self.get_name())
                   for section, changes in grouped.items()}
            if "config" in new:
                self.on_config(new["config"], grouped["config"])
            if "task" in new:
                self.on_task(new["task"], grouped["task"])
            if "params" in new:
                self.on_params(new["params"], grouped["params"])
        except (ConfigError, ValueError) as err:
            return SetParametersResult(successful=False, reason=str(err))
        except Exception as err:        # a value the checks let through but the node cannot use: refused, it runs on
            self.get_logger().error(f"refused a parameter change it could not apply: {type(err).__name__}: {err}")
            return SetParametersResult(successful=False, reason=f"could not apply it: {type(err).__name__}: {err}")
        for section, value in new.items():
            for name, changed in grouped[section].items():
                # Provenance: a run changed while it runs says so in its log (and the recorder keeps the
                # /parameter_events that rclpy publishes for it).
                # (The step it takes effect at is the next, or this one if the node still waits for the rest of
                # this step's inputs: the step is named as what it knows, its newest input.)
                self.get_logger().info(f"parameter {name} changed after an input of step {self.last_step}: "
                                       f"{getattr(getattr(self, section), name)!r} -> {changed!r}")
            setattr(self, section, value)
        return SetParametersResult(successful=True)

    def on_config(self, new_config, changes: dict) -> None:
        """Apply a validated change to the core; raise ConfigError to refuse it."""

    def on_task(self, new_task, changes: dict) -> None:
        """Apply a validated change of the goal task (reach radius, training goal period)."""

    def on_params(self, new_params, changes: dict) -> None:
        """Apply a validated change of a node-only parameter that is not read-only; raise ConfigError to refuse."""

    def status_values(self) -> dict[str, str]:
        """What else this node reports on /diagnostics with the rest, once a second (a count that changes every
        step would otherwise send a report every step)."""
        return {}

    def report_now(self) -> None:
        """Send this node's diagnostics at once (at the end of a run, its final counts)."""
        self._reported = None
        self._check_graph()

    def reads(self) -> list[str]:
        """The topics this node subscribes to (a node with subscriptions of its own says so)."""
        return [sub.topic_name for _, sub in self._inputs]

    def writes(self) -> list[str]:
        """The topics of the table this node publishes."""
        return [p.pub.topic_name for p in self._outputs]

    def _check_graph(self) -> None:
        """Every input topic must have one publisher (a second one is foreign: in lock-step its messages would
        compete with the graph's for the same steps). The node's diagnostics go out once a second, and at once
        when what they say changes: they also tell the supervisor which inputs this node reads and how many
        subscribers each of its outputs has matched, so that it starts the run only when no first message can be
        lost. (The first call, with the node made, logs what it is.)"""
        if not self._announced:
            self._announced = True
            self.get_logger().info(
                f"up: parameters from {', '.join(self._params_files) or 'the defaults'}; reads "
                f"{', '.join(self.reads()) or 'nothing'}; publishes "
                f"{', '.join(p.pub.topic_name for p in self._outputs) or 'nothing'}")
        for topic, sub in self._inputs:
            # (Counted in the DDS graph: the run's partition keeps a foreign publisher from matching the reader.)
            extra = self.count_publishers(sub.topic_name) - 1
            if extra > self.foreign.get(topic, 0):
                self.foreign[topic] = extra
                self.get_logger().warning(
                    f"foreign publisher on {sub.topic_name}: {extra + 1} publishers, the graph has one; the run's DDS "
                    f"partition keeps its messages out (unless a Fast DDS profile of your own is in force)")
        values = {"rejected_messages": self.rejected, "last_rejection": self.last_rejection,
                  "foreign_publishers": sum(self.foreign.values()),
                  "foreign_topics": ",".join(sorted(self.foreign)),
                  "inputs": ",".join(topic for topic, _ in self._inputs),
                  "subscribers": ",".join(f"{p.topic}={p.pub.get_subscription_count()}" for p in self._outputs)}
        now = time.monotonic()
        if values == self._reported and now - self._last_report < 1.0:
            return
        self._reported, self._last_report = values, now
        values = {**values, **self.status_values()}
        level = DiagnosticStatus.WARN if self.rejected or self.foreign else DiagnosticStatus.OK
        status = DiagnosticStatus(level=level, name=self.get_fully_qualified_name(), hardware_id="hk",
                                  message="inputs refused or foreign publishers seen" if level else "ok",
                                  values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
        self._diagnostics.publish(DiagnosticArray(header=Header(stamp=self.get_clock().now().to_msg()),
                                                  status=[status]))

    def close(self) -> None:
        """At shutdown (hk_common.spin): what the run left in this node's log."""
        self.get_logger().info(f"stopping: {self.rejected} input message(s) refused"
                               + (f", foreign publishers on {', '.join(sorted(self.foreign))}" if self.foreign else ""))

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
        pub = TopicPublisher(self, topic, self.topics[topic])
        self._outputs.append(pub)
        return pub

    def subscribe(self, topic: str, callback: Callable[[int, list[float]], None]):
        """Subscribe to a topic of the topic table (read as CDR bytes: no message objects are built);
        malformed messages are rejected before ``callback``."""
        read = reader(topic, self.topics[topic])

        def on_raw(raw: bytes):
            try:
                step, values = read(raw)
            except (BadMessage, cdr.CdrError) as err:
                self.reject(str(err))
                return
            if step > self.last_step:
                self.last_step = step
            callback(step, values)
        sub = intra.raw_subscription(self, Float64MultiArray, topic, on_raw, LOCKSTEP_QOS)
        self._inputs.append((topic, sub))
        return sub
