"""The input gate of every stage (ROS-free): physical bounds, reference clipping, seeded drops,
the held last valid sample in lockstep, and staleness."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from ghv_ros.runtime.input_gate import (ACCEPT, ANGLES_AERO, BODY_RATES, DEG, DROP, REJECT, CommandLimits,
                                            DropInjector, InputGate, StaleMonitor, checker_for, clip_reference,
                                            reference_checker)
from ghv_ros.runtime.schedule import InputSpec, TickInputs

P = 10_000_000  # 100 Hz, ns


def estimate(**kw):
    base = dict(airspeed=5900.0, alpha=0.032, beta=0.0, phi=0.0, theta=0.032, psi=0.0, p=0.0, q=0.0, r=0.0,
                altitude=80_000.0)
    base.update(kw)
    return SimpleNamespace(**base)


def reference(kind=ANGLES_AERO, **kw):
    nan = math.nan
    base = dict(command_type=kind, alpha=nan, beta=nan, phi=nan, theta=nan, psi=nan, p=nan, q=nan, r=nan,
                airspeed=nan)
    base.update(kw)
    return SimpleNamespace(**base)


@pytest.mark.parametrize("field,value,why", [
    ("alpha", math.nan, "alpha is NaN"),
    ("beta", math.inf, "beta is inf"),
    ("alpha", math.radians(90.0), "alpha = 1.5708 is outside (-1.5708, 1.5708)"),
    ("beta", -math.radians(95.0), "beta = "),
    ("airspeed", 0.0, "airspeed = 0 is outside (0, 30000)"),
    ("airspeed", -5.0, "airspeed = -5"),
    ("q", -math.inf, "q is -inf"),
    ("r", 25.0, "r = 25 is outside [-20, 20]"),
    ("theta", 2.0, "theta = 2"),
    ("altitude", math.nan, "altitude is NaN"),
    ("psi", math.inf, "psi is inf"),
])
def test_state_estimate_outside_the_physical_bounds_is_rejected_with_the_reason(field, value, why):
    check = checker_for("StateEstimate")
    assert check(estimate()) is None
    got = check(estimate(**{field: value}))
    assert got is not None and got.startswith(why), got


def test_vehicle_state_allows_nan_engine_power_only():
    check = checker_for("VehicleState")
    truth = SimpleNamespace(**vars(estimate()), north=0.0, east=0.0, mach=6.0, dynamic_pressure=1474.0,
                            engine_power=math.nan, throttle=0.36)
    assert check(truth) is None
    truth.mach = math.nan
    assert check(truth) == "mach is NaN"


def test_reference_checks_the_fields_of_its_type_and_the_consumer_type():
    aero = reference_checker(ANGLES_AERO)
    assert aero(reference(alpha=0.05, beta=0.0)) is None            # unused fields NaN: fine
    assert aero(reference(alpha=math.nan, beta=0.0)) == "alpha is NaN"
    assert aero(reference(alpha=0.05, beta=0.0, airspeed=-1.0)).startswith("airspeed = -1")
    assert "needs 0" in aero(reference(BODY_RATES, p=0.1, q=0.0, r=0.0))
    assert "command_type = 7" in aero(reference(7))
    rates = reference_checker(BODY_RATES)
    assert rates(reference(BODY_RATES, p=0.1, q=0.0, r=0.0)) is None
    assert rates(reference(BODY_RATES, p=math.inf, q=0.0, r=0.0)) == "p is inf"


def test_surface_command_and_measurement_checks():
    check = checker_for("SurfaceCommand")
    ok = SimpleNamespace(names=["a", "b"], deflection=[0.1, -0.1], throttle=math.nan)   # NaN keeps the throttle
    assert check(ok) is None
    assert check(SimpleNamespace(names=[], deflection=[0.1, math.nan], throttle=0.3)) == "deflection[1] is NaN"
    assert check(SimpleNamespace(names=["a"], deflection=[0.1, 0.1], throttle=0.3)) == "1 names for 2 deflections"
    assert check(SimpleNamespace(names=[], deflection=[0.1], throttle=1.5)).startswith("throttle = 1.5")
    meas = checker_for("Measurement")
    m = SimpleNamespace(**vars(estimate()), has_airspeed=True, has_attitude=True, has_rates=True,
                        has_alpha_beta=False, has_altitude=False)
    m.alpha = m.beta = m.altitude = math.nan        # not measured: NaN by design
    assert meas(m) is None
    m.q = math.nan
    assert meas(m) == "q is NaN"
    with pytest.raises(ValueError, match="no validity check"):
        checker_for("NoSuchType")


def test_reference_beyond_the_command_limits_is_clipped_and_counted():
    limits = CommandLimits(alpha_rad=(-10 * DEG, 20 * DEG), beta_rad=(-8 * DEG, 8 * DEG), rate_rad_s=1.0)
    ref = reference(alpha=45 * DEG, beta=-9 * DEG)
    assert clip_reference(ref, limits) == ["alpha", "beta"]
    assert ref.alpha == pytest.approx(20 * DEG) and ref.beta == pytest.approx(-8 * DEG)
    within = reference(alpha=5 * DEG, beta=1 * DEG)
    assert clip_reference(within, limits) == [] and within.alpha == 5 * DEG
    rates = reference(BODY_RATES, p=-3.0, q=0.5, r=0.0)
    assert clip_reference(rates, limits) == ["p"] and rates.p == -1.0
    gate = InputGate()
    gate.add("reference/command", reference_checker(ANGLES_AERO), clip_to=limits)
    assert gate.admit("reference/command", 0, reference(alpha=30 * DEG, beta=0.0))[0] == ACCEPT
    assert gate.admit("reference/command", P, reference(alpha=100 * DEG, beta=0.0))[0] == REJECT  # > 90 deg
    h = gate.health["reference/command"]
    assert (h.accepted, h.clipped, h.rejected) == (1, 1, 1)
    with pytest.raises(ValueError, match="low < high"):
        CommandLimits(alpha_rad=(0.2, 0.1))


def test_drops_are_seeded_per_stamp_and_never_the_first_sample():
    d = DropInjector(0.1, seed=3, topics=["sensors/measurement"])
    stamps = range(0, 20_000 * P, P)
    dropped = [s for s in stamps if d.drops("/sensors/measurement", s)]
    assert 1800 < len(dropped) < 2200                                   # 10 % of 20,000
    again = DropInjector(0.1, seed=3, topics=["/sensors/measurement"])
    assert dropped == [s for s in stamps if again.drops("sensors/measurement", s)]  # same samples
    other = DropInjector(0.1, seed=4, topics=["sensors/measurement"])
    assert dropped != [s for s in stamps if other.drops("sensors/measurement", s)]
    assert not d.drops("estimate/state", dropped[0])                    # not a listed topic
    assert not DropInjector(0.0, 3, ["sensors/measurement"]).active
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        DropInjector(1.5)
    gate = InputGate(DropInjector(1.0, 0, ["estimate/state"]))          # drop everything ...
    gate.add("estimate/state", checker_for("StateEstimate"))
    assert gate.admit("estimate/state", 0, estimate())[0] == ACCEPT     # ... but the first sample
    assert gate.admit("estimate/state", P, estimate())[0] == DROP
    assert gate.health["estimate/state"].dropped == 1


def test_lockstep_stage_holds_its_last_valid_sample_for_a_rejected_or_dropped_one():
    tick = TickInputs([InputSpec("estimate", P)])
    tick.add("estimate", 0, "e@0")
    assert not tick.ready(P)
    tick.add_lost("estimate", P)                     # rejected (or dropped) sample of t = 10 ms
    assert tick.ready(P) and tick.get("estimate", P) == "e@0"
    assert tick.latest_valid_stamp("estimate") == 0
    # A valid sample of the same stamp arriving later wins, and a lost mark never hides a valid one.
    tick.add("estimate", P, "e@10")
    assert tick.get("estimate", P) == "e@10"
    tick.add("estimate", 2 * P, "e@20")
    tick.add_lost("estimate", 2 * P)
    assert tick.get("estimate", 2 * P) == "e@20" and tick.latest_valid_stamp("estimate") == 2 * P


def test_stale_monitor_flags_inputs_older_than_the_timeout():
    m = StaleMonitor(timeout_ns=30 * P)
    assert m.check(10 * P, {"a": 0, "b": None}) == ()             # 100 ms old, b not received yet
    assert m.check(30 * P, {"a": 0}) == ()                         # exactly the timeout: not stale
    assert m.check(31 * P, {"a": 0, "b": 30 * P}) == ("a",)
    assert m.check(32 * P, {"a": 0, "b": 30 * P}) == ("a",)
    assert m.check(33 * P, {"a": 33 * P, "b": 30 * P}) == ()
    assert m.stale_instants == 2 and m.episodes == [(31 * P, ("a",), 31 * P)]
    assert StaleMonitor(0).check(10**12, {"a": 0}) == ()           # 0: disabled


def test_samples_off_the_producer_grid_or_far_ahead_of_the_clock_are_rejected():
    gate = InputGate(max_ahead_ns=100 * P)                         # 1 s
    gate.add("estimate/state", checker_for("StateEstimate"))
    assert gate.admit("estimate/state", 5 * P, estimate(), now_ns=4 * P, producer_period_ns=P)[0] == ACCEPT
    verdict, why = gate.admit("estimate/state", 5 * P + 5_000_000, estimate(), now_ns=4 * P, producer_period_ns=P)
    assert verdict == REJECT and "not an instant of its producer" in why
    verdict, why = gate.admit("estimate/state", 200 * P, estimate(), now_ns=4 * P, producer_period_ns=P)
    assert verdict == REJECT and "ahead of this node's clock" in why
    # An invalid value is reported as such, whatever its stamp.
    assert gate.admit("estimate/state", 7, estimate(alpha=math.nan), 0, P) == (REJECT, "alpha is NaN")
    assert gate.health["estimate/state"].reasons == {"alpha NaN": 1, "stamp off grid": 1, "stamp ahead": 1}
    assert "rejected 3, dropped 0 (alpha NaN 1, stamp ahead 1, stamp off grid 1)" in gate.summary()


def test_released_instants_keep_only_the_hold_sample_so_strays_cannot_crowd_out_needed_ones():
    tick = TickInputs([InputSpec("estimate", P)], keep=8)
    for k in range(5):
        tick.add("estimate", k * P, f"e@{k}")
    tick.add_lost("estimate", 5 * P)
    tick.release(5 * P)              # instant 5 computed (with e@4 standing in for the lost e@5)
    assert tick.get("estimate", 5 * P) == "e@4" and tick.get("estimate", 3 * P) is None  # released
    assert tick.ready(5 * P)
    for k in range(6, 13):           # 7 more: with keep = 8 none of them is evicted
        tick.add("estimate", k * P, f"e@{k}")
    assert tick.get("estimate", 6 * P) == "e@6" and tick.get("estimate", 12 * P) == "e@12"
