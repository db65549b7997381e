"""Sensors node: noisy measurements of what the vehicle can measure.

Not implemented yet: this executable starts a PendingComponentNode (see ghv_ros/nodes/pending.py)
with the final name, rate parameter and topics, and publishes nothing.
"""

from ghv_ros.nodes.pending import pending_main

INPUTS = ("truth/state",)
OUTPUTS = ("sensors/measurement",)


def main(args=None) -> int:
    return pending_main("sensors", 100.0, INPUTS, OUTPUTS, args)


if __name__ == "__main__":
    raise SystemExit(main())
