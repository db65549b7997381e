# What one node published, per topic, over its whole run. Each node sends it once, when its run
# ends (the plant reaching duration_s, SIGINT or SIGTERM), on /ghv/publish_counts, reliable and
# transient-local. The recorder compares it with what it wrote (loss accounting, README
# "Recording"). Counts are numbers of messages (1).

std_msgs/Header header          # stamp: the node's clock when its run ended (simulated time with use_sim_time)

string node                     # node name, e.g. "plant"
string reason                   # why the run ended: "run_complete", "SIGINT", "SIGTERM", "error"
string[] topics                 # fully qualified topic names, e.g. "/truth/state"
uint64[] counts                 # messages published on each topic of topics, same order
