# One node's end-of-run report: what it published, per topic, over its whole run, and the health
# counters of its run. Each node sends it once, when its run ends (the plant reaching duration_s,
# SIGINT or SIGTERM), on /ghv/publish_counts, reliable and transient-local. The recorder compares
# the counts with what it wrote (loss accounting, README "Recording"); the recorder and the
# launcher derive the run's verdict from the reports (ghv_ros/recording/verdict.py). Counts are
# numbers of messages or instants (1).

std_msgs/Header header          # stamp: the node's clock when its run ended (simulated time with use_sim_time)

string node                     # node name, e.g. "plant"
string run_id                   # the run's id (parameter run_id, set by ghv launch; "" when run alone)
string reason                   # why the run ended: "run_complete", "SIGINT", "SIGTERM", "error", or
                                # the plant's "diverged: ...", "stalled: ...", "another graph: ..."
string[] topics                 # fully qualified topic names, e.g. "/truth/state"
uint64[] counts                 # messages published on each topic of topics, same order
string[] health                 # health counter names, e.g. "stale_instants", "rejected_inputs"
uint64[] health_counts          # their values, same order
