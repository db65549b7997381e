"""The stages of the node graph, their default rates and the topics each produces (ROS-free).

Every node declares the rates of *all* stages (parameters ``graph.<stage>_rate_hz``, normally set
once for every node by the ``/**:`` section of the experiment's parameter file), so that a
consumer knows each producer's period and can apply the latency semantics of
``ghv_ros.components.schedule``. ``graph.clock_mode`` is ``lockstep`` or ``realtime``.
"""

from __future__ import annotations

from ghv_ros.topics import TOPICS

#: stage -> default rate, Hz. The plant's rate here is its *output* rate (it integrates at 1/dt_s).
DEFAULT_RATES_HZ: dict[str, float] = {
    "plant": 100.0,
    "sensors": 100.0,
    "estimator": 100.0,
    "position_ndi": 100.0,
    "velocity_ndi": 100.0,
    "unstart_monitor": 100.0,
    "reference": 100.0,
}

CLOCK_MODES = ("lockstep", "realtime")

#: Nodes that subscribe to truth/state: the plant starts once all of those launched are there.
TRUTH_SUBSCRIBERS = ("sensors", "estimator", "unstart_monitor", "recorder")

#: topic -> stage that produces it
PRODUCER: dict[str, str] = {t.name: t.publisher for t in TOPICS}
