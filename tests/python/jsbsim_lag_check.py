"""Flies an exported aerosens lag model in JSBSim and prints its history, frame by frame.

Usage: python3 jsbsim_lag_check.py AERO_XML SYSTEM_XML CHORD_FT SPAN_FT DT SECONDS

Builds the minimal aircraft of jsbsim_check.py with the exported lag system included beside
the aerodynamics, starts it at 1000 ft, 100 ft/s, alpha 5 deg with a pitch rate of 0.5 rad/s,
and lets it fly free for SECONDS at the time step DT. Prints one JSON object per frame, from
the initial condition on: the time, what the lag model reads (airspeed, c/(2V), alpha, its
rate, q and its rate) and the coefficients JSBSim computed. The caller flies the aerosens lag
model through the same history and compares.
"""

import json
import os
import shutil
import sys
import tempfile

import jsbsim

from jsbsim_check import AIRCRAFT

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
    system = os.path.splitext(os.path.basename(system_xml))[0]
    root = tempfile.mkdtemp(prefix="aerosens_jsbsim_lag_")
    try:
        folder = os.path.join(root, "aircraft", "section")
        os.makedirs(folder)
        shutil.copy(aero_xml, os.path.join(folder, "aero.xml"))
        shutil.copy(system_xml, os.path.join(folder, system + ".xml"))
        aircraft = AIRCRAFT.format(area=chord * span, span=span, chord=chord).replace(
            '<aerodynamics file="aero"/>',
            '<system file="{}"/>\n  <aerodynamics file="aero"/>'.format(system),
        )
        with open(os.path.join(folder, "section.xml"), "w") as f:
            f.write(aircraft)
        fdm = jsbsim.FGFDMExec(root)
        fdm.set_debug_level(0)
        # Before the model loads: each filter takes its time step when it is built.
        fdm.set_dt(dt)
        if not fdm.load_model("section"):
            sys.exit("JSBSim could not load the aircraft with its lag system")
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
    finally:
        shutil.rmtree(root)


if __name__ == "__main__":
    main()
