# Inlet unstart status (section 3.7.1). The inlet unstarts when (alpha, beta) leaves the outer
# ellipse and restarts only once back inside the inner ellipse (hysteresis).
# Ellipse levels are dimensionless: < 1 inside, 1 on the boundary, > 1 outside.

std_msgs/Header header

bool unstarted                  # true while the inlet is unstarted
float64 outer_level             # ellipse level w.r.t. the outer (unstart) ellipse, 1
float64 inner_level             # ellipse level w.r.t. the inner (restart) ellipse, 1
float64 mach                    # Mach number the ellipses were scaled to, 1
uint32 unstart_count            # unstart events since start
uint32 restart_count            # restart events since start
float64 last_unstart_time       # simulated time of the last unstart, s (NaN if none)
float64 last_restart_time       # simulated time of the last restart, s (NaN if none)
