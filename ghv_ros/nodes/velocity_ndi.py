"""Velocity-level NDI node: desired body rates -> four surface commands.

Not implemented yet: this executable starts a PendingComponentNode (see ghv_ros/nodes/pending.py)
with the final name, rate parameter and topics, and publishes nothing.
"""

from ghv_ros.nodes.pending import pending_main

INPUTS = ("estimate/state", "control/body_rate_command")
OUTPUTS = ("control/surface_command", "control/velocity_diagnostics")


def main(args=None) -> int:
    return pending_main("velocity_ndi", 100.0, INPUTS, OUTPUTS, args)


if __name__ == "__main__":
    raise SystemExit(main())
