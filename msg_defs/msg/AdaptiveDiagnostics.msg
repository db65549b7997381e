# Internal state of an adaptive NDI law, one message per step of the law.

std_msgs/Header header

string law                      # "tracking", "smsc", "bfsc", "observer_based", "sampled_data", ...
string level                    # "position" or "velocity"

float64[] tracking_error        # e = y - y_m (or x - x_d), units of the tracked outputs
float64[] pseudo_control        # nu, units of the level's derivative
float64[] weights               # W hat, flattened column-major
uint32[] weights_shape          # rows, columns of W hat
float64[] lambda_hat            # Lambda hat (or delta Lambda hat), flattened column-major
uint32[] lambda_shape           # rows, columns
float64[] weight_column_norms   # norm of each column of W hat (compare with its projection bound)
bool projection_active          # the projection operator modified the update this step
float64[] constraint_terms      # SMSC modulation function / BFSC bounding function values
bool recovery_mode              # BFSC: recovery bounding functions in force (inlet unstarted)

# Input health of the node (README "Faults"); counts since the start of the run.
string[] input_topics           # the node's inputs, in this order in the arrays below
uint64[] rejected_inputs        # per input: messages rejected (NaN, inf or out of range)
uint64[] dropped_inputs         # per input: messages dropped by fault injection (fault.drop_*)
uint64 clipped_references       # reference commands clipped to the command limits
bool stale                      # an input is stale at this instant: last command held, adaptation frozen
string[] stale_inputs           # the inputs that are stale at this instant
uint64 stale_instants           # instants spent stale since the start

# Rate and latency watch of the node's inputs (realtime only; components/rate_watch.py, README
# "Faults"): reported, no action of its own (the stale timeout triggers the hold). Per input in
# the order of input_topics; NaN before a full watch.window_s; empty in lockstep (not watched).
float64[] input_rate_hz         # achieved rate of valid samples over the window, Hz
float64[] input_latency_s       # mean latency over the window (node clock at arrival - stamp), simulated s
string[] slow_inputs            # inputs below watch.min_rate_fraction of their set rate at this instant
string[] late_inputs            # inputs whose latency exceeds watch.max_latency_s at this instant
uint64 rate_episodes            # slow-input episodes (onsets) since the start, all inputs
uint64 latency_episodes         # late-input episodes (onsets) since the start, all inputs

# Observer-based laws (chapters 4-6): the adaptive term nu = W hat^T b(xc) of (4.59) / (5.60)
# and its alpha-hat-independent part nu1 (4.62) / (5.63) and nu2 = nu - nu1, per rate axis
# (E5: q; E7/E9: p, q, r), rad/s^2. The estimator node feeds them to the observer / EnKF (the
# assumed-model rate prediction f hat + g hat u - nu). Empty for the other laws.
float64[] adaptive_term         # nu
float64[] adaptive_term1        # nu1
float64[] adaptive_term2        # nu2
