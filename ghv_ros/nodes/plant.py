"""Plant node: integrates the vehicle model (GHV 6-DOF, GHV longitudinal, F-16) and owns /clock.

Not implemented yet: this executable starts a PendingComponentNode (see ghv_ros/nodes/pending.py)
with the final name, rate parameter and topics, and publishes nothing.
"""

from ghv_ros.nodes.pending import pending_main

INPUTS = ("control/surface_command", "disturbance")
OUTPUTS = ("truth/state", "truth/actuators")


def main(args=None) -> int:
    return pending_main("plant", 1000.0, INPUTS, OUTPUTS, args)


if __name__ == "__main__":
    raise SystemExit(main())
