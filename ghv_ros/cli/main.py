"""The `ghv` command (placeholder filled by later verbs)."""
import sys


def main(argv=None):
    print("ghv: no verbs yet", file=sys.stderr)
    return 2
