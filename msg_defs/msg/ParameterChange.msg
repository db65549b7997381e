# One parameter of a node changed in flight (run-time tuning, README "Run-time tuning"): sent by
# the node once, at the instant the new value takes effect, on /ghv/parameter_changes (reliable,
# transient-local), and recorded with the run, so that `ghv sim --tuning-from RUN.mcap` repeats
# the tuned run in process.

std_msgs/Header header          # stamp: the simulated instant t_k from which the new value applies

string node                     # node name, e.g. "velocity_ndi"
string name                     # parameter name, e.g. "kv_diag"
string old_value                # the value before, as JSON (a number or a list of numbers)
string new_value                # the value from t_k on, as JSON
