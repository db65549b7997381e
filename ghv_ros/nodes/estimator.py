"""Estimator node: truth pass-through, nonlinear observer or EnKF.

Not implemented yet: this executable starts a PendingComponentNode (see ghv_ros/nodes/pending.py)
with the final name, rate parameter and topics, and publishes nothing.
"""

from ghv_ros.nodes.pending import pending_main

INPUTS = ("sensors/measurement", "control/surface_command")
OUTPUTS = ("estimate/state",)


def main(args=None) -> int:
    return pending_main("estimator", 100.0, INPUTS, OUTPUTS, args)


if __name__ == "__main__":
    raise SystemExit(main())
