"""Flies an exported aerosens lag model in JSBSim and prints its history, frame by frame.

Usage: python3 jsbsim_lag_check.py AERO_XML SYSTEM_XML CHORD_FT SPAN_FT DT SECONDS

Builds the minimal aircraft of jsbsim_aircraft.py with the exported lag system included beside
the aerodynamics, starts it at 1000 ft, 100 ft/s, alpha 5 deg with a pitch rate of 0.5 rad/s,
and lets it fly free for SECONDS at the time step DT. Prints one JSON object per frame, from
the initial condition on: the time, what the lag model reads (airspeed, c/(2V), alpha, its
rate, q and its rate) and the coefficients JSBSim computed. The caller flies the aerosens lag
model through the same history and compares.
"""

import json
import sys

from jsbsim_aircraft import aircraft, load

PROPERTIES = [
    "velocities/vt-fps",
    "aero/ci2vel",
    "aero/alpha-rad",
    "aero/alphadot-rad_sec",
    "velocities/q-aero-rad_sec",
    "accelerations/qdot-rad_sec2",
    "aero/coefficient/CL_total",
    "aero/coefficient/CD_total",
    "aero/coefficient/Cm_total",
]


def main():
    aero_xml, system_xml = sys.argv[1], sys.argv[2]
    chord, span, dt, seconds = (float(a) for a in sys.argv[3:7])
    with aircraft(aero_xml, chord, span, system_xml) as root:
        fdm = load(root, dt)
        fdm["ic/h-sl-ft"] = 1000.0
        fdm["ic/vt-fps"] = 100.0
        fdm["ic/alpha-deg"] = 5.0
        fdm["ic/q-rad_sec"] = 0.5
        fdm.run_ic()
        frames = int(round(seconds / dt))
        for _ in range(frames + 1):
            row = {name: fdm[name] for name in PROPERTIES}
            row["t"] = fdm.get_sim_time()
            print(json.dumps(row))
            fdm.run()


if __name__ == "__main__":
    main()
