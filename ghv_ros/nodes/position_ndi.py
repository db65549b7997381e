"""Position-level NDI node: alpha, beta (or Euler angles) -> desired body rates.

Not implemented yet: this executable starts a PendingComponentNode (see ghv_ros/nodes/pending.py)
with the final name, rate parameter and topics, and publishes nothing.
"""

from ghv_ros.nodes.pending import pending_main

INPUTS = ("estimate/state", "reference/command", "inlet/status")
OUTPUTS = ("control/body_rate_command", "control/position_diagnostics")


def main(args=None) -> int:
    return pending_main("position_ndi", 100.0, INPUTS, OUTPUTS, args)


if __name__ == "__main__":
    raise SystemExit(main())
