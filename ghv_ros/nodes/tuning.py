"""Run-time gain tuning of the NDI nodes through the ROS 2 parameter services.

``RuntimeTuning(node, component)`` registers a parameter callback
(``Node.add_on_set_parameters_callback``) on a position- or velocity-level NDI node. A request
to ``/<node>/set_parameters`` (``ros2 param set``, or rclpy's ``AsyncParameterClient``) is then
handled as follows, all parameters of one request together (atomically):

1. rclpy first applies the parameter's declared descriptor (type; range where one is declared;
   ``read_only`` for every parameter no law tunes, ``runtime/parameters.ParamSpec.tunable``):
   a wrong type or a read-only parameter is refused with rclpy's own reason.
2. A parameter outside the component's in-flight-tunable gains (``component.tunable_gains``;
   ``PositionNdiComponent.TUNABLE_GAINS`` per law, ``VelocityNdiComponent.TUNABLE_GAINS``) is
   refused with "parameter 'X' of node 'N' is not tunable in flight: restart the node with the
   new value" and the list of tunable ones. Laws without tunable gains (the velocity node's
   sampled-data and observer-based laws) refuse every parameter so.
3. The new values are checked as at start-up: the component's config dataclass validates the
   configuration with them (``config_io.tuned_config``: finite numbers, list lengths, the
   ranges of ``__post_init__``); a refusal names the parameter, the node and the allowed range.
4. An accepted change is queued (the parameter reads back its new value at once). The node
   installs it at the start of its next instant (``StageNode._advance``: the first
   instant t_k computed after the change was accepted) with ``component.set_gains`` and prints
   one line per parameter:

       [velocity_ndi] tuned kv_diag = [9.0, 9.0, 9.0] (was [7.5, 7.5, 7.5]), effective from t = 1.230 s

   Which output changes first: an error-feedback or reference-model gain changes the command
   of t_k itself; an adaptation gain changes the update made at t_k, so the command from
   t_{k+1} on (component ``set_gains`` docstrings).
5. Each installed change is also published, stamped t_k, on ``/ghv/parameter_changes``
   (``ghv_msgs/msg/ParameterChange``: node, name, old and new value as JSON); the recorder
   records it with the run, and ``ghv sim --tuning-from RUN.mcap`` installs the same changes at
   the same instants (``parameter_changes(path)`` reads them back).

Everything runs in the node's single-threaded executor, so a request is handled between two
callbacks, never inside an instant. In lockstep the instant t_k depends on when the request
arrives (it is reported, not fixed); from t_k on the run is as deterministic as before
(``ghv sim``'s ``tuning`` argument replays the same change at the same instant, bit for bit).
"""

from __future__ import annotations

import json

from rcl_interfaces.msg import SetParametersResult

from ghv_ros.runtime.config_io import NOT_TUNABLE, tuned_config
from ghv_ros.nodes.executable import qos_for, say
from ghv_ros.topics import PARAMETER_CHANGES


def _fmt(value) -> str:
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(repr(float(v)) for v in value) + "]"
    return repr(value)


def _fmt_t(t_ns: int) -> str:
    return f"{t_ns * 1e-9:.3f}" if t_ns % 1_000_000 == 0 else f"{t_ns * 1e-9:.9f}"


class RuntimeTuning:
    """The parameter callback and the queue of accepted gain changes of one NDI node.

    Parameters
    ----------
    node : rclpy Node (a ``StageNode``)
        Create this at the end of the node's constructor (after every ``declare_*``: rclpy calls
        the callback for declarations too). The node calls ``apply(t_ns)`` from
        ``StageNode._advance`` (as ``node.tuning``).
    component
        The node's ROS-free law component: ``config``, ``tunable_gains`` and ``set_gains(**kw)``
        (``PositionNdiComponent``, ``VelocityNdiComponent``); a component without
        ``tunable_gains`` has none.
    """

    def __init__(self, node, component) -> None:
        self.node = node
        self.component = component
        self.tunable: tuple[str, ...] = tuple(getattr(component, "tunable_gains", ()))
        self._queued_config = getattr(component, "config", None)  # the config with the queued changes
        self.pending: list[dict] = []  # accepted requests (name -> value), oldest first
        self.applied: list[tuple[int, str, object, object]] = []  # (t_ns, name, new, old)
        from ghv_msgs.msg import ParameterChange

        self._msg_cls = ParameterChange
        self._pub = node.counted_publisher(ParameterChange, PARAMETER_CHANGES, qos_for(PARAMETER_CHANGES))
        node.add_on_set_parameters_callback(self._on_set_parameters)

    def _refuse(self, reason: str) -> SetParametersResult:
        self.node.get_logger().warning(f"parameter change refused: {reason}")
        return SetParametersResult(successful=False, reason=reason)

    def _on_set_parameters(self, params) -> SetParametersResult:
        name = self.node.get_name()
        gains = {}
        for p in params:
            if p.name not in self.tunable:
                which = (f"in-flight-tunable: {', '.join(self.tunable)}" if self.tunable else
                         "this law has no in-flight-tunable gains")
                return self._refuse(f"parameter '{p.name}' of node '{name}' is {NOT_TUNABLE} ({which})")
            value = p.value
            gains[p.name] = list(value) if not isinstance(value, (str, bytes, int, float)) else value
        try:
            new = tuned_config(self._queued_config, self.tunable, gains)
        except ValueError as exc:
            names = ", ".join(f"'{k}'" for k in gains)
            return self._refuse(f"parameter {names} of node '{name}' refused: {exc}")
        self._queued_config = new
        self.pending.append(gains)
        return SetParametersResult(successful=True)

    def apply(self, t_ns: int) -> None:
        """Install the queued changes at the start of instant t_ns (ns) and log each."""
        if not self.pending:
            return
        batch, self.pending = self.pending, []
        name = self.node.get_name()
        for gains in batch:
            old = {k: getattr(self.component.config, k) for k in gains}
            new = self.component.set_gains(**gains)
            for k in gains:
                self.applied.append((t_ns, k, getattr(new, k), old[k]))
                say(f"[{name}] tuned {k} = {_fmt(getattr(new, k))} (was {_fmt(old[k])}), "
                      f"effective from t = {_fmt_t(t_ns)} s", flush=True)
                msg = self._msg_cls(node=name, name=k, old_value=_json(old[k]), new_value=_json(getattr(new, k)))
                msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t_ns, 1_000_000_000)
                self._pub.publish(msg)


def _json(value) -> str:
    return json.dumps([float(v) for v in value] if isinstance(value, (tuple, list)) else value)
