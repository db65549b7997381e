# Estimated state with the diagnostics of the estimator that produced it.
# Units: ft/s, rad, rad/s. Standard deviations have the units of their state.

std_msgs/Header header          # stamp: simulated time the estimate refers to

string estimator                # "truth", "observer" or "enkf"

float64 airspeed                # VT hat, ft/s
float64 alpha                   # alpha hat, rad
float64 beta                    # beta hat, rad
float64 phi                     # rad
float64 theta                   # rad
float64 psi                     # rad
float64 p                       # rad/s
float64 q                       # rad/s
float64 r                       # rad/s
float64 altitude                # ft (measured or assumed; the assumed model's dynamic pressure)

# Diagnostics
string[] state_names            # names of the estimator's own state vector, in order
float64[] std_dev               # 1-sigma of each state (EnKF: ensemble spread); empty for observers
float64[] innovation            # measurement minus predicted measurement, units of each measurement
uint32 ensemble_size            # EnKF members N; 0 for other estimators
bool gain_hurwitz               # observer: HO Hurwitz at this step (true for other estimators)
float64 max_real_eigenvalue     # observer: largest real part of the eigenvalues of HO, 1/s
uint64 rejected_inputs          # measurements rejected (NaN, out of range, stale) since start
