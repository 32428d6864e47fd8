"""Flies an exported aerosens database section (2-D tables in alpha and Mach) in JSBSim and
prints what JSBSim computes.

Usage: python3 jsbsim_tables_check.py AERO_XML CHORD_FT SPAN_FT CASES_JSON

CASES_JSON is a list of [mach, alpha_deg, q_rad_sec]. For each case the script builds the
minimal aircraft of jsbsim_aircraft.py around the exported <aerodynamics>, sets the initial
condition (10000 ft, the Mach number, alpha, pitch rate), runs it and prints one JSON object
per line: the state the tables read (aero/alpha-rad, velocities/mach, velocities/q-aero-rad_sec,
aero/alphadot-rad_sec, aero/ci2vel) and every aero/coefficient/* function. The caller
interpolates database.csv at the same state and compares.
"""

import json
import sys

from jsbsim_aircraft import aircraft, load

NAMES = [f"aero/coefficient/{c}_{t}" for c in ("CL", "CD", "Cm") for t in ("basic", "q", "alphadot", "total")]


def main():
    aero_xml, chord, span = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    cases = json.loads(sys.argv[4])
    with aircraft(aero_xml, chord, span) as root:
        for mach, alpha_deg, q in cases:
            fdm = load(root)
            fdm["ic/h-sl-ft"] = 10000.0
            fdm["ic/mach"] = mach
            fdm["ic/alpha-deg"] = alpha_deg
            fdm["ic/q-rad_sec"] = q
            fdm.run_ic()
            state = {
                name: fdm[name]
                for name in [
                    "aero/alpha-rad",
                    "velocities/mach",
                    "velocities/q-aero-rad_sec",
                    "aero/alphadot-rad_sec",
                    "aero/ci2vel",
                ]
                + NAMES
            }
            print(json.dumps(state))


if __name__ == "__main__":
    main()
