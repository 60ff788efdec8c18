"""When a value a pilot reads at each surfacing stands out: the display's thresholds, in one place.

These only colour the screen; the engine's safety rules (engine.checks.safety) decide uploads.
"""
FAST_CURRENT_MPS = 0.3      # a depth-averaged current above this beats a 0.3 m/s glider: flagged
LOW_BATTERY_V = 11.0        # Slocum packs read about 15 V full; near 10 V the glider aborts for low power
LOW_CHARGE_PCT = 20.0       # relative charge left: time to plan the recovery
VACUUM_INHG = (6.0, 11.0)   # the hull's vacuum drifting out of this band means air (or water) getting in
LEAK_MIN_V = 2.0            # the leak detector reads about 2.5 V dry and drops when water bridges it
OVERDUE_S = 1800.0          # a surfacing this late past its expected time is overdue
